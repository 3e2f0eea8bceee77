"""Default SSL network addresses and ports (ssl-protocols.md §1).

Multicast streams are (group, port); the unicast services are ports on whichever host runs
the simulator. grSim publishes vision on its own port (10020), not on ssl-vision's 10006.
"""

from __future__ import annotations

from typing import Final

__all__ = [
    "GRSIM_COMMAND_PORT",
    "GRSIM_VISION",
    "REFEREE",
    "SIM_BLUE_PORT",
    "SIM_CONTROL_PORT",
    "SIM_YELLOW_PORT",
    "TRACKER",
    "VISION",
    "VISION_GROUP",
    "REFEREE_GROUP",
]

VISION_GROUP: Final = "224.5.23.2"
REFEREE_GROUP: Final = "224.5.23.1"

# ssl-vision SSL_WrapperPacket (detection + geometry)
VISION: Final[tuple[str, int]] = (VISION_GROUP, 10006)
# game controller Referee messages
REFEREE: Final[tuple[str, int]] = (REFEREE_GROUP, 10003)
# TrackerWrapperPacket (e.g. from the auto-referees' trackers)
TRACKER: Final[tuple[str, int]] = (VISION_GROUP, 10010)
# grSim's vision output
GRSIM_VISION: Final[tuple[str, int]] = (VISION_GROUP, 10020)

# grSim native command input (grSim_Packet), unicast
GRSIM_COMMAND_PORT: Final = 20011
# simulation protocol (ssl-simulation-protocol), unicast; replies go to the sender
SIM_CONTROL_PORT: Final = 10300
SIM_BLUE_PORT: Final = 10301
SIM_YELLOW_PORT: Final = 10302
