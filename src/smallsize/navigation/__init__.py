"""Navigation: rule obstacles, ERRT path planning, motion profiles, dynamic safety search.

`Navigator.step(world, targets, rules)` is the one call per frame for the whole team; the pieces
are usable on their own (`ObstacleSet`, `Planner`, `profile_2d`, `safety_search`). Their hot loops
are numba kernels; `warm_up()` loads them all (call it before the first frame of a match).
"""

from smallsize.navigation.errt import (
    ERRTParams,
    Planner,
    PlanResult,
    WaypointCache,
    plain_rrt_params,
)
from smallsize.navigation.motion import (
    MotionLimits,
    MotionParams,
    Profile1D,
    Profile2D,
    next_angular_velocity,
    next_velocity,
    profile_1d,
    profile_2d,
)
from smallsize.navigation.navigator import NavigationParams, Navigator, NavOutput, NavTarget
from smallsize.navigation.obstacles import ObstacleSet, box_from_rect, stadium
from smallsize.navigation.rules import NavigationRules
from smallsize.navigation.safety import (
    SafetyParams,
    SafetyResult,
    StaticObstacles,
    safety_search,
)
from smallsize.navigation.warmup import warm_up

__all__ = [
    "ERRTParams",
    "MotionLimits",
    "MotionParams",
    "NavOutput",
    "NavTarget",
    "NavigationParams",
    "NavigationRules",
    "Navigator",
    "ObstacleSet",
    "PlanResult",
    "Planner",
    "Profile1D",
    "Profile2D",
    "SafetyParams",
    "SafetyResult",
    "StaticObstacles",
    "WaypointCache",
    "box_from_rect",
    "next_angular_velocity",
    "next_velocity",
    "plain_rrt_params",
    "profile_1d",
    "profile_2d",
    "safety_search",
    "stadium",
    "warm_up",
]
