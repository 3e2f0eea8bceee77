"""The simulator's face against an airborne ball at half the robot's height, as the header
tactic models it (tactics/header.AIRBORNE_FACE): the normal restitution and what is kept along
the face, averaged over where in the physics sub-step the contact starts."""

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE
from smallsize.sim.world import BALL_RADIUS
from smallsize.tactics.header import AIRBORNE_FACE


def _bounces(speed: float, incidence_deg: float):
    sim = Simulator(
        FieldGeometry.division_b(), blue=1, yellow=0, realism="perfect", auto_referee=False
    )
    inc = math.radians(incidence_deg)
    d = np.array([-math.cos(inc), math.sin(inc)])  # toward the face (normal +x)
    normal, along = [], []
    for off in np.linspace(0.0, 0.03, 7):
        sim.teleport_robot(BLUE, 0, (0.0, 0.0), 0.0)
        start = np.array([0.08 + BALL_RADIUS, 0.0]) - (0.02 + off) * d
        sim.physics.set_ball((start[0], start[1], 0.09), (*(speed * d), -2.0), spin_rolling=False)
        sim.step({})
        sim.step({})
        _, v = sim.physics.ball_state()
        normal.append(v[0] / (speed * math.cos(inc)))
        along.append(v[1] / (speed * math.sin(inc)))
    return np.array(normal), np.array(along)


@pytest.mark.parametrize("incidence", [30.0, 50.0])
def test_the_airborne_face_matches_the_header_model(incidence):
    normal, along = _bounces(3.0, incidence)
    assert float(np.mean(normal)) == pytest.approx(AIRBORNE_FACE.gamma, abs=0.1)
    assert float(np.mean(along)) == pytest.approx(AIRBORNE_FACE.beta + AIRBORNE_FACE.gamma, abs=0.1)
    # The scatter that makes a standing header unreliable: the restitution depends on the
    # contact's phase within the physics sub-step (a finding, not a wish: see header.py).
    assert float(np.ptp(normal)) > 0.2
