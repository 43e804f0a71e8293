"""Path following for the differential-drive base: regulated pure pursuit, checkers, recoveries."""

from mapnav.control.checkers import GoalChecker, ProgressChecker
from mapnav.control.follower import FollowerConfig, RegulatedPurePursuit
from mapnav.control.recoveries import Recovery, back_up, default_recoveries, spin, wait

__all__ = [
    "FollowerConfig", "GoalChecker", "ProgressChecker", "Recovery", "RegulatedPurePursuit",
    "back_up", "default_recoveries", "spin", "wait",
]
