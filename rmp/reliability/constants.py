"""Named defaults that several modules share (the paper's values, Sec. 3). `rmp.io.robot.Robot` owns the
robot's own values; these are only the defaults of library functions called without a robot."""

from rmp.errors import InvalidParameter

PAPER_CICN = 0.1  # the paper's critical ICN
DEFAULT_SAMPLES = 40_000  # n_s, the paper's Monte Carlo samples per pose
DEFAULT_MAX_P_F = 0.001  # EPS, the chance constraint on P_bar_F at each point (reliable strategy)
DEFAULT_LINK_RADIUS = 0.005  # [m] every link a capsule of this radius when a robot file has no [collision] table

MAX_SAMPLES = 10_000_000  # n_s: the sample matrix and its per-sample constants take ~1.2 GB at this size


def check_samples(n_samples: int) -> int:
    """n_s as an int; InvalidParameter unless it is an integer in [2, MAX_SAMPLES]."""
    if int(n_samples) != n_samples or not 2 <= n_samples <= MAX_SAMPLES:
        raise InvalidParameter(f"number of samples must be an integer in [2, {MAX_SAMPLES:,}], got {n_samples}")
    return int(n_samples)


def check_cicn(cicn: float, name: str = "CICN") -> float:
    """CICN as a float; InvalidParameter unless it lies in (0, 1)."""
    cicn = float(cicn)
    if not (0.0 < cicn < 1.0):
        raise InvalidParameter(f"{name} must lie in (0, 1), got {cicn}")
    return cicn
