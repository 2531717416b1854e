"""Named defaults that several modules share (the paper's values, Sec. 3). `rmp.robot.Robot` owns the
robot's own values; these are only the defaults of library functions called without a robot."""

PAPER_CICN = 0.1  # the paper's critical ICN
DEFAULT_SAMPLES = 40_000  # n_s, the paper's Monte Carlo samples per pose
DEFAULT_MAX_P_F = 0.001  # EPS, the chance constraint on P_bar_F at each point (reliable strategy)
