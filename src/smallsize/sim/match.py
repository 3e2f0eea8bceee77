"""A full match in the embedded simulator: smallsize against a baseline opponent (or itself).

    result = run_match(MatchConfig(opponent="wall", seed=3))
    result.summary      # score, goals by situation and kind, passes, possession, fouls
    result.log_path     # the SSL log file of the match (vision, referee, debug annotations)

Headless and as fast as the machine allows. Every frame: the simulator advances, our Team reads
the vision and referee packets it produced, the opponent reads the simulator's state, and the
commands of both go to the next frame.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from smallsize.analysis.record import MatchRecorder
from smallsize.geom import FieldGeometry
from smallsize.io import debug_records
from smallsize.io.logfile import LogWriter, MessageType
from smallsize.sim.opponent_process import OpponentProcess, processes_worth_it
from smallsize.sim.opponents import OPPONENTS, make_opponent
from smallsize.sim.referee import RefereeConfig
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.team import Team, TeamConfig

DEBUG_EVERY = 6  # frames between debug annotations in the log (10 Hz)


@dataclass(frozen=True)
class MatchConfig:
    division: str = "B"
    team_size: int | None = None  # robots per team; None: 6 (B) / 11 (A)
    half_s: float = 300.0  # s of playing time per half
    opponent: str = "wall"  # "naive", "wall" or "smallsize"
    seed: int = 0
    realism: str = "realistic"
    log_path: Path | None = None  # None: no log
    placement: str = "team"  # "team": teams place the ball; "auto": the referee does
    # A scripted opponent in its own process, thinking while our team does (the same match,
    # frame for frame); None: where a second core is free.
    opponent_process: bool | None = None

    def field(self) -> FieldGeometry:
        if self.division not in ("A", "B"):
            raise ValueError("division must be A or B")
        return FieldGeometry.division_a() if self.division == "A" else FieldGeometry.division_b()

    @property
    def robots(self) -> int:
        return self.team_size or (11 if self.division == "A" else 6)


@dataclass(frozen=True)
class MatchResult:
    summary: dict
    log_path: Path | None
    frames: int
    sim_seconds: float
    wall_seconds: float


def run_match(
    config: MatchConfig, progress: Callable[[float, str, dict], None] | None = None
) -> MatchResult:
    """Play one match; `progress(fraction, stage, score)` is called about once a second."""
    if config.opponent not in (*OPPONENTS, "smallsize"):
        raise ValueError(f"unknown opponent {config.opponent!r}")
    field = config.field()
    n = config.robots
    scripted = config.opponent != "smallsize"
    referee = RefereeConfig(
        division=config.division,
        half_duration_s=config.half_s,
        blue_name="smallsize",
        yellow_name=config.opponent,
        placement=config.placement,
        # Scripted opponents do not place the ball: the referee places for them.
        yellow_can_place_ball=not scripted,
        blue_goalkeeper=0,
        yellow_goalkeeper=0,
        first_kickoff_team=BLUE if config.seed % 2 else YELLOW,
    )
    sim = Simulator(
        field, blue=n, yellow=n, seed=config.seed, realism=config.realism, referee=referee
    )
    latency, vision_frames = match_latencies(sim)
    ours = Team(BLUE, field, config=latency, seed=config.seed)
    in_process = scripted and (
        processes_worth_it() if config.opponent_process is None else config.opponent_process
    )
    # The scripted team sees the simulator's state as late as we see our vision.
    opponent_args = (config.opponent, YELLOW, field, config.seed + 1, vision_frames)
    if not scripted:
        theirs = Team(YELLOW, field, config=latency, seed=config.seed + 1)
    elif in_process:
        theirs = OpponentProcess(*opponent_args)
    else:
        theirs = make_opponent(*opponent_args)
    recorder = MatchRecorder(field.half_length, field.half_width, field.goal_width)
    names = {BLUE: "smallsize", YELLOW: config.opponent}
    writer = LogWriter(config.log_path) if config.log_path else None
    commands: dict = {}
    start = time.perf_counter()
    last_progress = start
    total = 2 * config.half_s
    frames = 0
    stage_name = "NORMAL_FIRST_HALF_PRE"
    try:
        while True:
            out = sim.step(commands)
            frames += 1
            ref = out.referee
            if in_process:
                theirs.submit(out.truth, ref)  # it thinks while our team does
            team_out = ours.step(out.vision, ref)
            if in_process:
                their_cmds = theirs.result()
            elif scripted:
                their_cmds = theirs.step(out.truth, ref)
            else:
                their_cmds = theirs.step(out.vision, ref).commands
            commands = {BLUE: team_out.commands, YELLOW: their_cmds}
            recorder.add(out.truth, ref, out.events)
            if writer is not None:
                stamp = int((referee.start_unix_us + out.t * 1e6) * 1000)
                for packet in out.vision:
                    writer.write(stamp, MessageType.SSL_VISION_2014, packet)
                if ref is not None:
                    writer.write(stamp, MessageType.SSL_REFBOX_2013, ref)
                if frames % DEBUG_EVERY == 0:
                    writer.write(
                        stamp,
                        MessageType.BLANK,
                        debug_records.encode({"team": "blue", **_compact(team_out.debug)}),
                    )
            if ref is not None:
                stage_name = (
                    ref.DESCRIPTOR.fields_by_name["stage"]
                    .enum_type.values_by_number[ref.stage]
                    .name
                )
                if stage_name == "POST_GAME":
                    break
            now = time.perf_counter()
            if progress is not None and now - last_progress > 1.0:
                last_progress = now
                score = recorder.summary(names)["score"]
                progress(min(_played(sim) / total, 1.0), stage_name, score)
            if out.t > 4 * total + 600:  # a referee that never ends the match: stop anyway
                break
    finally:
        if writer is not None:
            writer.close()
        if in_process:
            theirs.close()
    wall = time.perf_counter() - start
    summary = recorder.summary(names)
    summary["sim_seconds"] = round(sim.t, 1)
    summary["wall_seconds"] = round(wall, 1)
    summary["seed"] = config.seed
    return MatchResult(summary, config.log_path, frames, sim.t, wall)


def match_latencies(sim: Simulator) -> tuple[TeamConfig, int]:
    """(our team's latency settings, the scripted opponent's perception delay in frames).

    The embedded simulator hands packets and commands over at frame boundaries, so its
    latencies are whole frames: the team's latency compensation is told what they really are,
    and a scripted opponent sees the state as late as the team sees its vision."""
    frame = sim.frame_dt
    vision_frames = math.ceil(sim.realism.vision_latency / frame - 1e-9)
    config = TeamConfig(
        vision_latency=vision_frames * frame,
        radio_latency=max(math.ceil(sim.realism.radio_latency / frame - 1e-9), 1) * frame,
    )
    return config, vision_frames


def _played(sim: Simulator) -> float:
    """Playing time so far, from the referee's stage clock."""
    state = sim.referee.state if sim.referee is not None else None
    if state is None:
        return 0.0
    half = sim.referee.config.half_duration_s
    left = max(state.stage_time_left_s, 0.0)
    stage = int(state.stage)
    if stage <= 1:
        return half - left if stage == 1 else 0.0
    if stage in (2, 3):
        return half
    return 2 * half - left if stage == 4 else 2 * half


def _compact(debug: dict) -> dict:
    """What goes into the log every few frames: play, roles, intents, paths."""
    play = debug.get("play", {})
    return {
        "t": debug.get("t"),
        "game": debug.get("game"),
        "play": play.get("play") if isinstance(play, dict) else None,
        "roles": debug.get("roles"),
        "intents": debug.get("intents"),
        "paths": (debug.get("navigation") or {}).get("paths"),
    }
