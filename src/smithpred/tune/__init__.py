"""Tuning of the free design parameters under margin and robustness constraints (thesis Ch. 4).

:func:`tune` (see :mod:`smithpred.tune.search` for the specification), its problem definition
(:mod:`.problem`), the evaluation of one candidate (:mod:`.evaluate`) and the closed-form loop
response with refined margins it uses as its fast path (:mod:`.frequency`).
"""

from .problem import CONSTRAINTS, KINDS, OBJECTIVES
from .search import ConstraintCheck, Evaluation, ParetoFront, TuneResult, tune

__all__ = ["CONSTRAINTS", "KINDS", "OBJECTIVES", "ConstraintCheck", "Evaluation", "ParetoFront",
           "TuneResult", "tune"]
