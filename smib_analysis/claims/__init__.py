"""The claims ledger: every claim of the paper judged against the computed evidence.

:mod:`.evidence` reads the evidence off results objects (no physics is recomputed),
:mod:`.ledger` holds the claims of the abstract, Sections 2-5 and the theorems with their
quantitative criteria and turns per-variant results into verdicts, :mod:`.studies` the
claims that the studies (critical clearing time) decide.
"""

from .evidence import law_complexity, linear_summary, run_metrics, similarity, variant_evidence
from .ledger import (BS, CLAIMS, II, PROPOSED, VERDICTS, Claim, ClaimResult, MissingEvidence,
                     evaluate_claims)
from .studies import STUDY_CLAIMS, study_evidence

__all__ = ["Claim", "ClaimResult", "MissingEvidence", "CLAIMS", "STUDY_CLAIMS", "VERDICTS", "evaluate_claims",
           "run_metrics", "similarity", "linear_summary", "law_complexity", "variant_evidence", "study_evidence",
           "PROPOSED", "II", "BS"]
