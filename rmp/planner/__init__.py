"""The GA motion planners of Sec. 2.3: `plan`, its settings and results."""

from rmp.planner.ga import GASettings, PlanResult, Progress, plan, validate_task
from rmp.arch import path_valid, segments_valid

__all__ = ["GASettings", "PlanResult", "Progress", "plan", "path_valid", "segments_valid", "validate_task"]
