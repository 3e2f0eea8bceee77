"""What the game state forbids our robots right now, as navigation needs it.

The referee/game-state layer (not written yet) fills one `NavigationRules` per frame from the
referee command and hands it to `Navigator.step`; until then callers build it with the
constructors below, one per situation of ssl-rules.md section 3. Distances are the rules' own,
measured from the robot's edge as the rules measure them (the navigator adds the robot radius and
its safety margins). Positions are in the team-normalized frame (our goal at -x).

Situations (ssl-rules.md section 3) and their constructors:

- running play, FORCE_START: `NavigationRules()`, nothing.
- HALT: `halted()`, no robot moves.
- STOP: `stop()`, below 1.5 m/s, 0.5 m from the ball, 0.2 m from their defense area.
- their free kick: `their_free_kick()`, 0.5 m from the ball, 0.2 m from their defense area.
- our free kick: `our_free_kick()`, 0.2 m from their defense area.
- kick-off: `kickoff(ours, kicker)`, own half and outside the centre circle (our kicker
  exempt); at theirs also 0.5 m from the ball.
- penalty: `penalty(field, ours, kicker)`, 1 m behind the ball (our kicker exempt, and the
  keeper through its target's is_goalie).
- their ball placement: `their_placement(ball, target)`, 0.5 m from the ball-to-target stadium.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from smallsize.geom import FieldGeometry

__all__ = ["NavigationRules"]

# Rule distances (ssl-rules.md section 3), from the robot's edge.
STOP_SPEED = 1.5  # m/s
BALL_DISTANCE = 0.5  # m, STOP and the opponent's free kicks and kick-off
DEFENSE_AREA_DISTANCE = 0.2  # m, from the opponent defense area in STOP and free kicks
PLACEMENT_DISTANCE = 0.5  # m, from the ball-to-target segment of the opponent's placement
PENALTY_DISTANCE = 1.0  # m behind the ball for everyone but the kicker and the keeper


@dataclass(frozen=True)
class NavigationRules:
    """Game-state restrictions on where our robots may be and how fast they may go.

    speed_limit: the rules' robot speed limit (m/s), or None. The navigator plans
        `NavigationParams.speed_limit_margin` below it.
    ball_keepout: distance (m) from the robot's edge to the ball's centre to keep, or None.
    their_defense_area_distance: distance (m) to keep from the opponent defense area, on top of
        staying out of it.
    placement: (start, end) of the segment from the ball to the opponent's placement target to
        keep `placement_distance` from, or None.
    own_half: every robot stays in our half (robot edge behind the halfway line).
    center_circle: every robot stays outside the centre circle.
    penalty_line_x: robots stay behind this x, on the side given by penalty_side (-1: x below
        the line, our penalty kick; +1: x above it, theirs), robot edge included; or None.
    exempt: robot ids the ball, kick-off and penalty zones and the placement stadium do not
        bind: the kicker of our kick-off, free kick or penalty, our ball placer.
    halt: nothing moves (HALT): every command is zero.
    """

    speed_limit: float | None = None
    ball_keepout: float | None = None
    their_defense_area_distance: float = 0.0
    placement: tuple[tuple[float, float], tuple[float, float]] | None = None
    placement_distance: float = PLACEMENT_DISTANCE
    own_half: bool = False
    center_circle: bool = False
    penalty_line_x: float | None = None
    penalty_side: int = -1
    exempt: frozenset[int] = field(default_factory=frozenset)
    halt: bool = False

    def __post_init__(self) -> None:
        if self.speed_limit is not None and not self.speed_limit > 0.0:
            raise ValueError(f"speed_limit must be positive, got {self.speed_limit}")
        if self.ball_keepout is not None and not self.ball_keepout >= 0.0:
            raise ValueError(f"ball_keepout must be >= 0, got {self.ball_keepout}")
        if not self.their_defense_area_distance >= 0.0:
            raise ValueError("their_defense_area_distance must be >= 0")
        if self.penalty_side not in (-1, 1):
            raise ValueError(f"penalty_side must be -1 or +1, got {self.penalty_side}")
        if self.placement is not None:
            a, b = self.placement
            pts = (tuple(float(v) for v in a), tuple(float(v) for v in b))
            if not all(len(q) == 2 and all(np.isfinite(q)) for q in pts):
                raise ValueError("placement must be two finite 2D points")
            object.__setattr__(self, "placement", pts)
        object.__setattr__(self, "exempt", frozenset(int(i) for i in self.exempt))

    def binds(self, robot_id: int) -> bool:
        """Whether the ball, kick-off and penalty zones apply to this robot."""
        return robot_id not in self.exempt

    # ----- one constructor per situation --------------------------------------------------

    @classmethod
    def halted(cls) -> NavigationRules:
        """HALT: nothing moves."""
        return cls(halt=True)

    @classmethod
    def stop(cls) -> NavigationRules:
        """STOP: slower than 1.5 m/s, 0.5 m from the ball, 0.2 m from their defense area."""
        return cls(
            speed_limit=STOP_SPEED,
            ball_keepout=BALL_DISTANCE,
            their_defense_area_distance=DEFENSE_AREA_DISTANCE,
        )

    @classmethod
    def their_free_kick(cls) -> NavigationRules:
        return cls(ball_keepout=BALL_DISTANCE, their_defense_area_distance=DEFENSE_AREA_DISTANCE)

    @classmethod
    def our_free_kick(cls) -> NavigationRules:
        return cls(their_defense_area_distance=DEFENSE_AREA_DISTANCE)

    @classmethod
    def kickoff(cls, ours: bool, kicker: int | None = None) -> NavigationRules:
        """PREPARE_KICKOFF: own half, outside the centre circle; our kicker may go in it.

        At their kick-off the 0.5 m ball distance holds too (the circle already keeps it, but
        the game-state layer keeps the same rules through their NORMAL_START).
        """
        exempt = frozenset({kicker}) if (ours and kicker is not None) else frozenset()
        return cls(
            own_half=True,
            center_circle=True,
            ball_keepout=None if ours else BALL_DISTANCE,
            exempt=exempt,
        )

    @classmethod
    def penalty(
        cls,
        field: FieldGeometry,
        ours: bool,
        kicker: int | None = None,
        ball: tuple[float, float] | None = None,
    ) -> NavigationRules:
        """PREPARE_PENALTY: everyone but the kicker and the keeper 1 m behind the ball.

        The ball lies on the penalty mark (or at `ball`). At our penalty we attack +x, so
        "behind" is x < ball - 1 m; at theirs it is x > ball + 1 m. The keeper is exempt through
        its target's `is_goalie`; our kicker through `exempt`.
        """
        mark = field.penalty_mark(ours=not ours) if ball is None else np.asarray(ball, float)
        side = -1 if ours else 1
        exempt = frozenset({kicker}) if (ours and kicker is not None) else frozenset()
        return cls(
            penalty_line_x=float(mark[0]) + side * PENALTY_DISTANCE,
            penalty_side=side,
            ball_keepout=None if ours else BALL_DISTANCE,
            exempt=exempt,
        )

    @classmethod
    def their_placement(cls, ball, target) -> NavigationRules:
        """The opponent places the ball: keep 0.5 m from the ball-to-target stadium."""
        a = tuple(float(v) for v in np.asarray(ball, float)[:2])
        b = tuple(float(v) for v in np.asarray(target, float)[:2])
        return cls(placement=(a, b))
