"""The claims ledger: every claim of the paper judged against the computed evidence, under every reading.

:mod:`.readings` names the variant axes (``T_r`` reading, measurement model, limits, model
options) and their product; :mod:`.evidence` reads the evidence off results objects (no
physics is recomputed); :mod:`.criteria` holds every threshold and tolerance;
:mod:`.verdicts` is the framework (claim, cell, verdict, "depends on <axes>");
:mod:`.checks` and :mod:`.ledger` are the paper's claims; :mod:`.studies` the claims the
studies (critical clearing time) decide; :mod:`.closest` picks the reading closest to the
paper's figures; :mod:`.user` judges a user's controllers against the paper's laws.
"""

from .checks import BS, II, PROPOSED
from .closest import closest_reading
from .evidence import (complexity_proxies, law_complexity, linear_summary, run_metrics, similarity,
                       variant_evidence, window_metrics)
from .ledger import CLAIMS, FIGURE_CLAIMS
from .readings import AXIS_LABELS, AXIS_ORDER, Reading, product
from .studies import STUDY_CLAIMS, study_evidence
from .user import (PAPER_LAWS, lyapunov_summary, user_claims, user_evidence_by_variant, user_study_evidence,
                   user_variant_evidence)
from .verdicts import NOT_MEASURABLE, VERDICTS, Cell, Claim, ClaimResult, MissingEvidence, evaluate_claims

__all__ = ["Claim", "ClaimResult", "Cell", "MissingEvidence", "NOT_MEASURABLE", "CLAIMS", "STUDY_CLAIMS",
           "FIGURE_CLAIMS", "VERDICTS", "evaluate_claims", "run_metrics", "window_metrics", "similarity",
           "linear_summary", "law_complexity", "complexity_proxies", "variant_evidence", "study_evidence",
           "closest_reading", "Reading", "product", "AXIS_ORDER", "AXIS_LABELS", "PROPOSED", "II", "BS",
           "PAPER_LAWS", "user_claims", "user_variant_evidence", "user_evidence_by_variant", "user_study_evidence",
           "lyapunov_summary"]
