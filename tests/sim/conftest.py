import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.simulator import Simulator


@pytest.fixture
def physics_sim():
    """Division A, no auto-referee, perfect vision unless asked otherwise."""

    def make(blue=1, yellow=0, **kw):
        return Simulator(
            FieldGeometry.division_a(), blue=blue, yellow=yellow, auto_referee=False, **kw
        )

    return make
