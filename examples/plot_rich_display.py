"""
Rich display in Jupyter
=======================

In a notebook (and in this gallery) the package's results show themselves as tables:
a :class:`~smib_analysis.engines.SimulationResult` lists its lanes (scenario, status, the
time it stopped in s, samples, right-hand-side evaluations), a
:class:`~smib_analysis.modal.ModalResult` its modes (eigenvalue in 1/s, damping ratio,
natural frequency in rad/s, frequency in Hz, dominant state), and the claims ledger
(:meth:`smib_analysis.pipeline.Evidence.ledger`) every claim of the paper with its verdict.
Each is the object's ``_repr_html_`` (:mod:`smib_analysis.richdisplay`): a plain table, every
text escaped, no script.
"""

# %%
# A simulation
# ------------
# Case 2 (the mechanical power raised by 20 % from 0.5 s to 2.5 s) under the paper's law (16).
from smib_analysis import PlantParameters, ReportConfig, modal_analysis, open_loop_statespace, run_pipeline, simulate

result = simulate("2", "backstepping_like", t_end=3.0)
assert "<table>" in result._repr_html_()
print(repr(result))
result

# %%
# The modes of the open loop
# --------------------------
# The exact linearisation at the equilibrium x_e, at the paper's parameters (T_r = 0.02 s).
modes = modal_analysis(open_loop_statespace(PlantParameters.paper()))
print(f"{len(modes.modes)} modes; slowest eigenvalue {modes.eigenvalues[0]:.4f} 1/s")
modes

# %%
# The claims ledger
# -----------------
# A small pipeline (Case 2 only, one reading, no sweeps or studies): the claims that need
# Case 1 or the studies are "not evaluated" here; the report judges all of them.
config = ReportConfig(t_end=3.0, figure_horizon=3.0, cases=("2",), compare_tr_readings=[], compare_measurements=[],
                      limits="off", sweeps=False, studies=False, workers=1)
ledger = run_pipeline(config, quiet=True).ledger()
print(f"{len(ledger)} claims: " + ", ".join(f"{v} {sum(c.verdict == v for c in ledger)}"
                                            for v in sorted({c.verdict for c in ledger})))
ledger
