"""What a user writes with the public API, checked by mypy (``tox -e typecheck``; never run by pytest).

mypy reads the package's hints through ``smib_analysis/__init__.py`` (``py.typed``); a wrong hint on a
public name, or a public name that disappears, fails the check.
"""

from __future__ import annotations

import smib_analysis as sa
from smib_analysis import (ClosedLoop, LoopSpec, PlantParameters, ReportConfig, SimulationResult, SmibInputError,
                           available_controllers, closed_loop_statespace, get_case, get_controller, simulate)

params: PlantParameters = PlantParameters.paper("second")
names: tuple[str, ...] = available_controllers()
ctrl = get_controller("backstepping_like")
loop = ClosedLoop(ctrl, "measured", params)
result: SimulationResult = simulate(get_case("1"), loop, t_end=3.0)
# one name per concept: params (plant and design alike), plant_params (the plant), design_params (the design)
other = params.replace(H=3.5)
loop2 = ClosedLoop("lqr", "measured", design_params=params, plant_params=other)
spec = LoopSpec("lqr", params=params, plant_params=other)
lqr = get_controller("lqr", design_params=params)
ss = closed_loop_statespace("lqr", other, design_params=params)
result2: SimulationResult = simulate("2", "lqr", params, plant_params=other, t_end=3.0)
config: ReportConfig = ReportConfig(t_end=4.0, cases=("2",))
version: str = sa.__version__
try:
    PlantParameters.paper("third")
except SmibInputError as exc:
    message: str = str(exc)
