"""Vision and radio imperfections: the `perfect` and `realistic` presets."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Realism:
    """How far the emulated cameras and radio are from ideal. Units: m, rad, s, probabilities."""

    name: str = "perfect"
    robot_pos_sigma: float = 0.0  # m, Gaussian per detection
    robot_angle_sigma: float = 0.0  # rad
    ball_pos_sigma: float = 0.0  # m
    # Time from capture until the packet reaches the team (camera + processing + network).
    vision_latency: float = 0.0
    # Time from capture until the vision system sends the packet (t_sent - t_capture).
    vision_processing: float = 0.0
    ball_missing_prob: float = 0.0  # a camera misses the ball in a frame
    robot_missing_prob: float = 0.0
    # Radio: command latency and the chance a robot's command is lost in a frame.
    radio_latency: float = 0.0
    radio_loss_prob: float = 0.0
    # Overlap between neighbouring cameras' views: a point this much farther from a camera than
    # from its nearest camera is still seen by it.
    camera_overlap: float = 1.0

    def with_(self, **changes) -> Realism:
        return replace(self, **changes)


PERFECT = Realism()

# Figures of ER-Force's "Realistic" simulator preset (config/simulator-realism/Realistic.txt):
# noise 1.3 mm / 1.4 mm / 0.01 rad, vision delay 35 ms plus 10 ms processing, 3 % command loss,
# 5 % missing ball detections. A radio latency of 10 ms is our assumption.
REALISTIC = Realism(
    name="realistic",
    robot_pos_sigma=0.0013,
    robot_angle_sigma=0.01,
    ball_pos_sigma=0.0014,
    vision_latency=0.045,
    vision_processing=0.010,
    ball_missing_prob=0.05,
    robot_missing_prob=0.0,
    radio_latency=0.010,
    radio_loss_prob=0.03,
)

PRESETS = {"perfect": PERFECT, "realistic": REALISTIC}


def realism_preset(name: str) -> Realism:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(
            f"unknown realism preset {name!r}; choose from {sorted(PRESETS)}"
        ) from None
