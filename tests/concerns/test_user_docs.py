"""The guide docs/user_controllers.md: its Python example runs and prints what the text says; it is linked."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
GUIDE = ROOT / "docs" / "user_controllers.md"


def test_the_guides_python_example_runs_from_the_repository_root():
    blocks = re.findall(r"```python\n(.*?)```", GUIDE.read_text(), flags=re.S)
    assert len(blocks) == 1
    out = subprocess.run([sys.executable, "-c", blocks[0]], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert lines[0].startswith("PolePlacement(gains=PolePlacementGains(p1=2.0, p2=3.0, p3=5.0, p4=20.0)")
    assert lines[2] == "[-20.0, -5.0, -3.0, -2.0]"  # the poles the design places (1/s)
    assert lines[3].startswith("ok ")


def test_the_guide_is_in_the_documentation_and_the_readme():
    assert "user_controllers" in (ROOT / "docs" / "index.md").read_text()
    readme = (ROOT / "README.md").read_text()
    assert "(docs/user_controllers.md)" in readme and "## Your own controller" in readme
    for example in ("pole_placement.py:PolePlacement", "pss_avr.py:PssAvr"):
        assert (ROOT / "examples" / "controllers" / example.split(":")[0]).is_file()
