"""The decision pipeline: one vision frame in, robot commands out (no I/O inside).

    team = Team(BLUE, seed=1)
    out = team.step(vision_packets, referee_message)
    out.commands    # RobotCommand per robot, in the robot's frame
    out.debug       # the play and why, roles, intents, paths: for the viewer and the log

perception -> game state -> predicates -> play selection -> role assignment -> tactics ->
navigation, once per call, in that order; data moves forward only. The same Team plays in the
embedded simulator, against grSim, on a real field or on a log replay.
"""

from __future__ import annotations

import gc
import logging
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from smallsize.evaluation.one_touch_config import load_one_touch_params
from smallsize.evaluation.opponent_roles import assign_opponent_roles
from smallsize.evaluation.predicates import WorldPredicates
from smallsize.geom import FieldGeometry
from smallsize.navigation.game_rules import navigation_rules
from smallsize.navigation.navigator import Navigator
from smallsize.perception.perception import Perception
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.skills.one_touch_aim import SHARED_KEY as ONE_TOUCH_KEY
from smallsize.skills.one_touch_aim import OneTouchParams
from smallsize.skills.restart import infer_restart_kick
from smallsize.strategy import DEFAULT_PLAYBOOK, PlaySelector, load_playbook
from smallsize.strategy.game_states import game_state_name
from smallsize.strategy.roles import RoleAssigner
from smallsize.strategy.selection import CreditEvent, TacticStatus
from smallsize.tactics import registry as tactic_registry
from smallsize.tactics.actuation import actuate, nav_target, step_tactic
from smallsize.tactics.base import Intent, Tactic, TacticContext
from smallsize.tactics.signals import PassBoard
from smallsize.world.command import RobotCommand
from smallsize.world.game_state import BLUE, YELLOW, GameState, GameStateTracker, Phase
from smallsize.world.state import WorldState

log = logging.getLogger(__name__)

__all__ = ["BLUE", "YELLOW", "Team", "TeamConfig", "TeamOutput"]


@dataclass(frozen=True)
class TeamConfig:
    """How the team is set up. Times in s."""

    playbook: Path = DEFAULT_PLAYBOOK
    division: str | None = None  # "A" / "B"; None: from the field size
    # Perception's latency compensation: vision (capture to us) and radio (us to the robot).
    vision_latency: float | None = None
    radio_latency: float | None = None
    adapt_weights: bool = True
    # Saved play weights to start from (JSON or .plb), or None for the playbook's priors.
    weights: Path | None = None
    # The team configuration (calibrated one-touch model, ...); missing file: defaults.
    team_config: Path = Path(__file__).resolve().parents[2] / "config" / "team.toml"
    # After the first frame (every lazy import and compiled kernel loaded), move everything
    # alive to Python's permanent GC generation (gc.freeze, once per process): a full
    # collection then walks only what was made since, not the ~160,000 objects of the modules,
    # the playbook and the simulator, which took a 20-70 ms frame each time. No command changes.
    freeze_gc: bool = True


@dataclass(frozen=True)
class TeamOutput:
    commands: list[RobotCommand]
    world: WorldState
    game: GameState
    debug: dict[str, Any] = field(default_factory=dict)


_GC_FROZEN = False
_KERNELS_WARM = False


def _warm_kernels_once() -> None:
    """Load the evaluation's compiled kernels (numba, cache=True) before the first frame
    needs them, as the navigator does for its own (`navigation.warmup`): loading one costs
    10-40 ms, which would otherwise land in a frame in the middle of play."""
    global _KERNELS_WARM
    if _KERNELS_WARM:
        return
    _KERNELS_WARM = True
    from smallsize.evaluation.free_angle import free_angle, free_angle_widths

    obstacles = np.array([[1.0, 0.1], [2.0, -0.3]])
    free_angle((0.0, 0.0), (4.5, -0.5), (4.5, 0.5), obstacles, 0.09, (-1.0, 0.0))
    free_angle_widths(np.zeros((2, 2)), (4.5, -0.5), (4.5, 0.5), obstacles, 0.09, (-1.0, 0.0))
    # The support planner (pass field, supporter views, choice, keep-clear factor): first
    # needed when a play first positions for a pass, 20-40 ms in that frame otherwise. A
    # throwaway planner on a small scene, with regions (the sub-grid's read-only points) and
    # without; the team's own planner and its memory are untouched.
    from smallsize.evaluation.supporters import SupportPlanner
    from smallsize.skills.one_touch_aim import solve_heading
    from smallsize.world.state import BallState, RobotState, WorldState

    def robot(rid: int, x: float, y: float) -> RobotState:
        return RobotState(rid, np.array([x, y]), 0.0, np.zeros(2), 0.0)

    world = WorldState(
        t=0.0,
        field=FieldGeometry.division_b(),
        ball=BallState(np.array([0.5, -1.0, 0.0215]), np.zeros(3)),
        ours=(robot(0, -4.0, 0.0), robot(1, 0.4, -1.0), robot(3, 1.0, 1.5), robot(4, 2.5, -2.0)),
        theirs=(robot(0, 4.0, 0.0), robot(1, 2.0, 1.0), robot(2, 1.5, -0.2)),
    )
    planner = SupportPlanner()
    box = (0.0, -2.5, 3.5, 2.5)
    planner.plan(
        world,
        (3, 4),
        "any",
        passer_id=1,
        regions={3: box, 4: box},
        keep_clear=[(4, (0.5, -1.0), (2.5, -2.0))],
    )
    planner.plan(world, (3, 4), "any", passer_id=1)
    # One-touch aiming (first needed at the first redirect).
    solve_heading((-2.0, 0.5), (1.0, 0.2), 3.0)
    # The kick analysis' chip fit (first needed at the first kick).
    from smallsize.perception.kick import fit_chip

    tau = np.array([0.02, 0.04, 0.06])
    cams = np.array([[0.0, 0.0, 4.0]] * 3)
    ground = np.column_stack([0.5 + 2.0 * tau, np.zeros(3)])
    fit_chip(tau, ground, cams, np.full(3, np.nan), np.array([0.5, 0.0]), 0.02, 0.003, 0.0215)


def _freeze_gc_once() -> None:
    """gc.freeze() once per process (see `TeamConfig.freeze_gc`)."""
    global _GC_FROZEN
    if not _GC_FROZEN:
        _GC_FROZEN = True
        gc.collect()
        gc.freeze()


class Team:
    """One team's controller. Owns every per-team memory (filters, plays, roles, caches)."""

    def __init__(
        self,
        our_color: int,
        field: FieldGeometry | None = None,
        config: TeamConfig | None = None,
        seed: int = 0,
    ) -> None:
        if our_color not in (YELLOW, BLUE):
            raise ValueError("our_color must be YELLOW (1) or BLUE (2)")
        self.our_color = our_color
        self.config = config or TeamConfig()
        rng = np.random.default_rng(seed)
        # Independent streams per layer, all from the one seed.
        self._rng_select, self._rng_nav, self._rng_tactics = rng.spawn(3)
        # A configured vision latency (the embedded simulator knows its own) is used as
        # given; otherwise perception measures it from the packets' capture times.
        self.perception = Perception(
            our_color,
            field,
            vision_latency=self.config.vision_latency,
            radio_latency=self.config.radio_latency,
            latency_source="configured" if self.config.vision_latency is not None else "observed",
        )
        division = self.config.division or ("A" if self.perception.field.field_length > 10 else "B")
        self.game_tracker = GameStateTracker(our_color, division)
        self.predicates = WorldPredicates()
        self.playbook = load_playbook(self.config.playbook)
        missing = tactic_registry.check_all(
            [
                *(
                    call.name
                    for play in self.playbook.plays
                    for role in play.roles
                    for call in role.tactics
                ),
                *(call.name for call in self.playbook.fill),
                "goalie",
            ]
        )
        if missing:
            raise ValueError(
                f"playbook {self.config.playbook} uses unimplemented tactics: {', '.join(missing)}"
            )
        self.selector = PlaySelector(self.playbook, self._rng_select)
        if self.config.weights is not None:
            self.selector.load_weights(self.config.weights)
        self.assigner = RoleAssigner()
        self.navigator = Navigator(self.perception.field, rng=self._rng_nav)
        _warm_kernels_once()
        self.passes = PassBoard()
        self.shared: dict[str, Any] = {"passes": self.passes}
        one_touch = load_one_touch_params(self.config.team_config, missing_ok=True)
        if one_touch:
            self.shared[ONE_TOUCH_KEY] = OneTouchParams(**one_touch)
        self._roles: dict[int, Tactic] = {}  # role number -> tactic object of the current step
        self._calls: dict[int, Any] = {}
        self._goalie: Tactic | None = None
        self._assignment: dict[int, int] = {}  # role number -> robot id
        self._oroles: dict[int, int] = {}  # opponent role number -> their robot id
        self._active_status: TacticStatus | None = None
        self._active_step: int | None = None
        self._scores = (0, 0)
        self._last_command_counter: int | None = None
        self._last_phase: Phase | None = None
        self._last_ours: bool | None = None
        self.frames = 0

    # ------------------------------------------------------------------------------------------
    def step(
        self,
        packets: Iterable = (),
        referee: referee_pb2.Referee | None = None,
        now: float | None = None,
    ) -> TeamOutput:
        """One frame: apply the new vision packets and the latest referee message.

        packets: SSL_WrapperPackets (or their bytes), or (packet, sender, recv_time) tuples as
        `UdpReceiver.drain()` gives them, whose receive times let perception measure latency."""
        self.frames += 1
        for packet in packets:
            if isinstance(packet, tuple):
                data, sender, recv_time = packet
                self.perception.process(data, recv_time=recv_time, sender=sender)
            else:
                self.perception.process(packet)
        if referee is not None:
            self.perception.update_referee(referee)
        world = self.perception.world(now)
        t = world.t
        game = self.game_tracker.update(referee, world.ball.pos, t)
        restart_began_play = (
            self._last_phase in (Phase.FREE_KICK, Phase.KICKOFF)
            and self._last_ours is True
            and game.phase is Phase.RUNNING
        )
        self._last_phase, self._last_ours = game.phase, game.ours
        self._credit(game, t)
        self.predicates.update(world, game)
        state_name = game_state_name(game.phase.value, game.ours)
        field_robots = [r for r in world.ours if r.robot_id != game.our_goalie]
        decision = self.selector.update(
            t,
            self.predicates.evaluator(),
            game_state=state_name,
            active_status=self._active_status,
            active_step=self._active_step,
            n_field_robots=len(field_robots),
        )
        self._update_roles(decision)
        ctx = TacticContext(
            world=world,
            game=game,
            t=t,
            shared=self.shared,
            goalie_id=game.our_goalie,
            rng=self._rng_tactics,
        )
        if restart_began_play:
            # Whoever put our restart's ball in play may not touch it again, even when no
            # kicking tactic saw its kick.
            infer_restart_kick(ctx)
        oroles = assign_opponent_roles(world, game, decision.oroles, previous=self._oroles)
        self._oroles = oroles.robots
        ctx.orole_robots = dict(oroles.robots)
        assignment = self.assigner.assign(
            ctx,
            dict(self._roles),
            active_role=decision.active_role or 1,
            offense=bool(self.predicates.offense),
            robots=field_robots,
            current=self._assignment,
            new_play=decision.new_play,
        )
        self._assignment = dict(assignment.robots)
        ctx.role_robots = dict(self._assignment)
        intents: dict[int, Intent] = {}
        labels: dict[int, str] = {}
        goalie = world.our_robot(game.our_goalie) if game.our_goalie is not None else None
        if goalie is not None:
            if self._goalie is None:
                self._goalie = tactic_registry.build_named("goalie")
            intents[goalie.robot_id] = step_tactic(self._goalie, ctx, goalie)
            labels[goalie.robot_id] = "goalie"
        for number, robot_id in self._assignment.items():
            robot = world.our_robot(robot_id)
            if robot is None:
                continue
            tactic = self._roles[number]
            intents[robot_id] = step_tactic(tactic, ctx, robot)
            labels[robot_id] = f"{number}:{tactic.describe()}"
        active = decision.active_role
        self._active_step = decision.step
        self._active_status = self._roles[active].status if active in self._roles else None
        kicker = self._assignment.get(active) if active is not None else None
        rules = navigation_rules(game, world, kicker)
        commands, nav_debug = self._navigate(world, game, intents, rules)
        self.passes.expire(t)
        self.perception.record_commands(commands)
        debug = {
            "t": t,
            "game": {"phase": game.phase.value, "ours": game.ours},
            "play": decision.debug,
            "roles": labels,
            "intents": {
                rid: {
                    "pos": it.pos,
                    "heading": it.heading,
                    "label": it.label,
                    "kick": it.kick_speed,
                }
                for rid, it in intents.items()
            },
            "navigation": nav_debug,
            "predicates": self.predicates.debug(),
            "assignment": assignment.debug,
        }
        if self.frames == 1 and self.config.freeze_gc:
            _freeze_gc_once()
        return TeamOutput(commands, world, game, debug)

    # ------------------------------------------------------------------------------------------
    def _update_roles(self, decision) -> None:
        """Keep each role's tactic object while its call stays the same; build new ones."""
        if decision.play is None:
            self._roles, self._calls = {}, {}
            return
        roles, calls = {}, {}
        for role in decision.roles:
            call = role.tactic(decision.step)
            old = self._calls.get(role.number)
            keep = (
                not decision.new_play
                and old is not None
                and old.same_call(call)
                and role.number in self._roles
            )
            roles[role.number] = self._roles[role.number] if keep else tactic_registry.build(call)
            calls[role.number] = call
        self._roles, self._calls = roles, calls
        self._assignment = {n: r for n, r in self._assignment.items() if n in roles}

    def _navigate(self, world, game, intents, rules):
        if game.phase is Phase.HALT:
            cmds = [RobotCommand(rid) for rid in intents]
            return cmds, {"halt": True}
        targets = [nav_target(rid, it, rid == game.our_goalie) for rid, it in intents.items()]
        try:
            out = self.navigator.step(world, targets, rules)
        except Exception:  # noqa: BLE001 - a planning failure must not stop the team
            log.exception("navigation failed; all robots stop this frame")
            return [RobotCommand(t.robot_id) for t in targets], {"error": "navigation failed"}
        commands = actuate(out.commands, intents, game)
        debug = dict(out.debug)  # with the paths (0.1 mm), for the viewer and the log
        if "paths" not in debug:  # its early answers (no robot on the field) have none
            debug = {"paths": {rid: np.round(p, 3).tolist() for rid, p in out.paths.items()}}
            debug.update(out.debug)
        return commands, debug

    def _credit(self, game: GameState, t: float) -> None:
        """Goals and restarts credit the responsible play (adaptive weights)."""
        scores = (game.our_score, game.their_score)
        if scores != self._scores:
            if scores[0] > self._scores[0]:
                self.selector.credit(CreditEvent.GOAL_FOR, t)
            if scores[1] > self._scores[1]:
                self.selector.credit(CreditEvent.GOAL_AGAINST, t)
            self._scores = scores
        if game.command_counter != self._last_command_counter:
            self._last_command_counter = game.command_counter
            event = {
                (Phase.FREE_KICK, True): CreditEvent.FREE_KICK_FOR,
                (Phase.FREE_KICK, False): CreditEvent.FREE_KICK_AGAINST,
                (Phase.PENALTY_PREPARE, True): CreditEvent.PENALTY_FOR,
                (Phase.PENALTY_PREPARE, False): CreditEvent.PENALTY_AGAINST,
            }.get((game.phase, game.ours))
            if event is not None:
                self.selector.credit(event, t)

    def save_weights(self, path: Path) -> None:
        """Write the learned play weights (call between matches, never inside step)."""
        self.selector.save_weights(path)
