"""Rare-event estimators of P_F at one pose: the failure margin in standard-normal space (`limit_state`) and
subset simulation on it (`subset`). Used by ``rmp evaluate --method subset`` and ``benchmarks/bench_rare.py``."""

from rmp.rare.limit_state import LimitState as LimitState
from rmp.rare.limit_state import limit_state as limit_state
from rmp.rare.subset import SubsetResult as SubsetResult
from rmp.rare.subset import subset_p_f as subset_p_f
from rmp.rare.subset import subset_run as subset_run
