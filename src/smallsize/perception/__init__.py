"""Perception: camera merge, robot and ball filters, kick and chip detection -> WorldState.

See perception.py for the data flow; the parameters are in config.py.
"""

from smallsize.perception.ball import BallEstimate, BallTracker
from smallsize.perception.config import (
    BallFilterConfig,
    InputConfig,
    KickConfig,
    PerceptionConfig,
    RobotFilterConfig,
    RobotModelConfig,
)
from smallsize.perception.detections import BLUE, YELLOW, CameraFrame, decode_detection
from smallsize.perception.kick import KickEvent
from smallsize.perception.logtrack import TrackSummary, track_log
from smallsize.perception.perception import CameraStatus, Perception
from smallsize.perception.robots import RobotBank
from smallsize.perception.tracker import TrackerSender, tracker_packet
from smallsize.perception.trajectory import BallTrajectory

__all__ = [
    "BLUE",
    "YELLOW",
    "BallEstimate",
    "BallFilterConfig",
    "BallTracker",
    "BallTrajectory",
    "CameraFrame",
    "CameraStatus",
    "InputConfig",
    "KickConfig",
    "KickEvent",
    "Perception",
    "PerceptionConfig",
    "RobotBank",
    "RobotFilterConfig",
    "RobotModelConfig",
    "TrackSummary",
    "TrackerSender",
    "decode_detection",
    "track_log",
    "tracker_packet",
]
