"""Play one match and print each foul of our team (blue) with what the team was doing: the
game phase it saw, the play, the robot's role and intent, its distance to the ball, and the
ball's last 2.5 s.

    python tools/trace_fouls.py --opponent wall --seed 5 --half 300

The same code path as `smallsize match` (the opponent inline). Fouls are read from the
referee's game events; events that are not fouls (ball out, goals, placement) are skipped.
"""

from __future__ import annotations

import argparse
import math
import sys

from smallsize.analysis import record
from smallsize.analysis.record import MatchRecorder
from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.sim import match
from smallsize.sim.truth import BLUE
from smallsize.team import Team


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--opponent", default="wall")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--half", type=float, default=300.0)
    args = ap.parse_args(argv)
    last = {"debug": {}}
    history: list[tuple] = []
    team_step, recorder_add = Team.step, MatchRecorder.add

    def step(self, *a, **k):
        out = team_step(self, *a, **k)
        if self.our_color == BLUE:
            last["debug"] = out.debug
        return out

    def add(self, truth, referee, events=()):
        recorder_add(self, truth, referee, events)
        cmd = referee.command if referee is not None else None
        history.append((truth.t, cmd, truth.ball_pos[:2].copy(), truth.ball_vel[:2].copy()))
        del history[:-150]
        for event in events:
            name = ge_pb2.GameEvent.Type.Name(event.type) if event.type else "UNKNOWN"
            body = getattr(event, event.WhichOneof("event") or "", None)
            if name in record._NOT_FOULS or getattr(body, "by_team", None) != BLUE:
                continue
            d = last["debug"]
            bot = getattr(body, "by_bot", None)
            if name == "BOT_CRASH_UNIQUE":
                bot = body.violator
            print(f"{truth.t:8.2f} {name} bot {bot} referee command {cmd}")
            print(f"    we saw {d.get('game')}, play {(d.get('play') or {}).get('play')}")
            print(f"    ball {truth.ball_pos[:2].round(2)} v {truth.ball_vel[:2].round(2)}")
            rows = truth.team_rows(BLUE) if bot is not None else ()
            rows = [i for i in rows if int(truth.robot_id[i]) == bot]
            if rows:
                i = rows[0]
                gap = math.hypot(*(truth.robot_pos[i] - truth.ball_pos[:2]))
                intent = (d.get("intents") or {}).get(bot, {}).get("label")
                print(
                    f"    robot {truth.robot_pos[i].round(2)} v {truth.robot_vel[i].round(2)} "
                    f"{gap:.3f} m from the ball, role {(d.get('roles') or {}).get(bot)}, "
                    f"intent {intent}"
                )
            for t, c, b, v in history[::15]:
                print(f"      t={t:.2f} command {c} ball {b.round(2)} v {v.round(2)}")

    Team.step, MatchRecorder.add = step, add
    result = match.run_match(
        match.MatchConfig(
            opponent=args.opponent, seed=args.seed, half_s=args.half, opponent_process=False
        )
    )
    print("score", result.summary["score"], "fouls", result.summary["fouls"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
