"""Where user controllers come from (smib_analysis.controllers.plugins): files, modules, installed plug-ins.

The plug-in is a real distribution on ``sys.path`` (a ``*.dist-info`` folder with ``entry_points.txt``
beside its package, in a test folder): ``importlib.metadata`` finds it as it finds an installed one.
"""

from __future__ import annotations

import json
import os
import pickle
import textwrap
import uuid

import pytest

from smib_analysis.controllers import get_controller, known_controllers, load_controller, plugins
from smib_analysis.errors import SmibInputError

from tests.user_helpers import EXAMPLES, write_controller
from tests.helpers import run_cli

GOOD = '''
def feedback(self, d):
    x1, x2, x3, x4 = d.x
    return [d.v_e[0] - d.k.k1 * x2, d.v_e[1] - d.k.k1 * x4]
'''


# ------------------------------------------------------------------ specs
@pytest.mark.parametrize("text, kind", [("a/b/c.py:Cls", "file"), ("c.py:Cls", "file"), ("pkg.mod:Cls", "module"),
                                        ("mod:Cls", "module"), ("lqr", "name"), ("my_plugin", "name")])
def test_spec_kinds(text, kind):
    assert plugins.parse_spec(text)[0] == kind


@pytest.mark.parametrize("text", ["", "a/b", "a.py:", "a.py:1Cls", "pkg..mod:Cls", ":Cls", "x:y:z", None, 3])
def test_bad_specs_are_refused(text):
    with pytest.raises(SmibInputError):
        plugins.resolve(text)


def test_file_spec_loads_registers_and_resolves(tmp_path):
    spec = write_controller(tmp_path, GOOD)
    cls = load_controller(spec)
    assert load_controller(spec) is cls  # imported once
    assert plugins.resolve(cls.name) == cls.name and plugins.resolve(spec) == cls.name
    ref = plugins.resolve(cls.name)
    assert isinstance(ref, str) and ref.spec.endswith(spec.split("/")[-1]) and os.path.isabs(ref.spec.split(":")[0])
    assert cls.name in known_controllers()
    assert type(get_controller(cls.name)) is cls
    back = pickle.loads(pickle.dumps(ref))
    assert back == ref and back.spec == ref.spec


def test_relative_and_absolute_paths_are_one_controller(tmp_path, monkeypatch):
    spec = write_controller(tmp_path, GOOD)
    monkeypatch.chdir(tmp_path)
    rel = os.path.basename(spec)
    assert load_controller(rel) is load_controller(spec)


@pytest.mark.parametrize("case", ["missing", "folder", "syntax", "raises", "no class", "not a controller"])
def test_files_that_cannot_give_a_controller(tmp_path, case):
    path = tmp_path / f"c_{uuid.uuid4().hex[:6]}.py"
    if case == "folder":
        path.mkdir()
    elif case == "syntax":
        path.write_text("def broken(:\n")
    elif case == "raises":
        path.write_text("import no_such_module_xyz\n")
    elif case == "no class":
        path.write_text("x = 1\n")
    elif case == "not a controller":
        path.write_text("class Law:\n    pass\n")
    with pytest.raises(SmibInputError) as info:
        load_controller(f"{path}:Law")
    text = str(info.value)
    assert "\n" not in text
    expected = {"missing": "existing Python file", "folder": "regular file", "syntax": "SyntaxError",
                "raises": "ModuleNotFoundError", "no class": "UserController subclass named Law",
                "not a controller": "UserController subclass named Law"}[case]
    assert expected in text


def test_a_name_is_one_controller(tmp_path):
    name = f"dup_{uuid.uuid4().hex[:6]}"
    load_controller(write_controller(tmp_path, GOOD, name=name))
    with pytest.raises(SmibInputError, match="already loaded"):
        load_controller(write_controller(tmp_path, GOOD, name=name))


def test_module_spec(tmp_path, monkeypatch):
    pkg = f"userpkg_{uuid.uuid4().hex[:6]}"
    (tmp_path / pkg).mkdir()
    (tmp_path / pkg / "__init__.py").write_text("")
    spec = write_controller(tmp_path / pkg, GOOD)
    module = os.path.basename(spec.split(":")[0])[:-3]
    monkeypatch.syspath_prepend(str(tmp_path))
    cls = load_controller(f"{pkg}.{module}:{spec.split(':')[1]}")
    assert cls.__module__ == f"{pkg}.{module}"
    with pytest.raises(SmibInputError, match="importable module"):
        load_controller(f"{pkg}.no_such:Cls")


def test_unknown_name_lists_what_is_allowed():
    with pytest.raises(SmibInputError) as info:
        plugins.resolve("no_such_controller")
    assert "'open_loop'" in info.value.allowed and "'backstepping_like'" in info.value.allowed
    assert "path/to/file.py:ClassName" in info.value.allowed


# ------------------------------------------------------------------ installed plug-ins
def _distribution(folder, ep_name, target, dist=None):
    """A distribution on a path folder: its package ``target`` module and ``<dist>-0.1.dist-info``."""
    dist = dist or f"smibplug{uuid.uuid4().hex[:6]}"
    (folder / f"{dist}-0.1.dist-info").mkdir()
    (folder / f"{dist}-0.1.dist-info" / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (folder / f"{dist}-0.1.dist-info" / "entry_points.txt").write_text(
        f"[{plugins.ENTRY_POINT_GROUP}]\n{ep_name} = {target}\n")
    return dist


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    name = f"plug_{uuid.uuid4().hex[:6]}"
    mod = f"smibplugmod_{uuid.uuid4().hex[:6]}"
    (tmp_path / f"{mod}.py").write_text(textwrap.dedent(f'''
        from smib_analysis.controllers.declare import UserController

        class PlugLaw(UserController):
            name = "{name}"
            label = "Plug-in law {name}"
            provenance = "an installed plug-in (test)"
            gains = {{"k1": 3.0}}

            def feedback(self, d):
                return [d.v_e[0] - d.k.k1 * d.x[1], d.v_e[1] - d.k.k1 * d.x[3]]
    '''))
    dist = _distribution(tmp_path, name, f"{mod}:PlugLaw")
    _distribution(tmp_path, f"broken_{name}", f"{mod}_missing:Nothing")
    monkeypatch.syspath_prepend(str(tmp_path))
    return {"name": name, "module": mod, "dist": dist}


def test_installed_plugin_is_listed_and_loads_by_name(plugin):
    found = {p["name"]: p for p in plugins.installed_plugins()}
    assert found[plugin["name"]]["value"] == f"{plugin['module']}:PlugLaw"
    assert found[plugin["name"]]["distribution"] == plugin["dist"]
    ref = plugins.resolve(plugin["name"])
    assert ref == plugin["name"] and ref.spec == f"{plugin['module']}:PlugLaw"
    assert get_controller(ref).gains.k1 == 3.0


def test_list_shows_plugins_and_a_broken_one_with_its_error(plugin, capsys):
    code, out, err = run_cli(["list", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    by = {p["name"]: p for p in data["plugins"]}
    assert by[plugin["name"]]["label"] == f"Plug-in law {plugin['name']}"
    assert "importable module" in by[f"broken_{plugin['name']}"]["error"]
    assert plugin["name"] in [c["name"] for c in data["user_controllers"]]
    code, out, err = run_cli(["list"], capsys)
    assert code == 0 and f"{plugin['name']:<29} {plugin['module']}:PlugLaw ({plugin['dist']})" in out


def test_a_plugin_runs_on_the_command_line(plugin, capsys):
    argv = ["simulate", "--case", "2", "--t-end", "3", "--controller", plugin["name"], "--no-explain"]
    code, out, err = run_cli(argv, capsys)
    assert code == 0, err
    assert f"case 2 | Plug-in law {plugin['name']} | measurement measured" in out and "status: " in out


def test_an_entry_point_must_be_named_like_its_class(tmp_path, monkeypatch):
    spec = write_controller(tmp_path, GOOD)
    mod = os.path.basename(spec.split(":")[0])[:-3]
    ep = f"other_{uuid.uuid4().hex[:6]}"
    _distribution(tmp_path, ep, f"{mod}:{spec.split(':')[1]}")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(SmibInputError, match="named like its class"):
        plugins.resolve(ep)


def test_example_files_load_through_their_spec():
    for spec in ("pole_placement.py:PolePlacement", "pss_avr.py:PssAvr"):
        cls = load_controller(f"{EXAMPLES}/{spec}")
        assert cls.name in known_controllers()


# ------------------------------------------------------------------ spawn workers
@pytest.mark.slow
def test_a_file_controller_runs_on_dask_spawn_workers(tmp_path):
    """Dask's workers are new processes (spawn): the task's controller is re-imported there from its spec."""
    from smib_analysis import executor_dask
    if not executor_dask.available():
        pytest.skip('needs the extra "smib-analysis[dask]"')
    from smib_analysis.executor import Executor
    from smib_analysis.studies.robustness import robustness_study
    name = plugins.resolve(f"{EXAMPLES}/pss_avr.py:PssAvr")
    local = robustness_study([name], n=2, seed=3, cases=("2",), executor=Executor("serial"), quiet=True)
    with Executor("dask", workers=1) as ex:
        remote = robustness_study([name], n=2, seed=3, cases=("2",), executor=ex, quiet=True)
    assert remote.to_csv() == local.to_csv() and "pss_avr" in remote.to_csv()


def test_unregister_frees_the_name_and_reimports_an_edited_file(tmp_path):
    from smib_analysis.controllers import unregister_controller
    name = f"unreg_{uuid.uuid4().hex[:6]}"
    spec = write_controller(tmp_path, GOOD, name=name)
    first = load_controller(spec)
    assert plugins.is_user_controller(name) and name in known_controllers()
    unregister_controller(name)
    assert not plugins.is_user_controller(name) and name not in known_controllers()
    with pytest.raises(SmibInputError, match="registry name"):
        plugins.controller_class(name)
    with pytest.raises(SmibInputError, match="one of"):
        get_controller(name)
    path = spec.split(":")[0]
    with open(path, "a") as fh:
        fh.write("\nEDITED = True\n")
    again = load_controller(spec)  # imported afresh: a new class from the edited file
    assert again is not first and again.name == name and __import__("sys").modules[again.__module__].EDITED
    assert type(get_controller(name)) is again
    unregister_controller(name)
    other = load_controller(write_controller(tmp_path, GOOD, name=name))  # another file may take the name now
    assert other.name == name and plugins.controller_class(name) is other
    unregister_controller(name)


@pytest.mark.parametrize("name", ["lqr", "open_loop", "no_such_law", 3, None])
def test_unregister_refuses_builtins_and_unknown_names_with_one_line(name):
    from smib_analysis.controllers import REGISTRY, unregister_controller
    n = len(REGISTRY)
    with pytest.raises(SmibInputError) as info:
        unregister_controller(name)
    text = str(info.value)
    assert "\n" not in text and ("built-in" in text) == (name in ("lqr", "open_loop"))
    assert len(REGISTRY) == n and ("lqr" not in REGISTRY or REGISTRY["lqr"] is not None)
