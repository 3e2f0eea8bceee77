"""A scripted opponent in its own process, so that it thinks while our team does.

Two SSL teams are two programs; in the embedded match they took turns on one core, and the
opponent cost about half as much as our team each frame. `OpponentProcess` runs the same
`ScriptedOpponent` (sim/opponents) in a child process: each frame the match hands it the
simulator's state and the referee message (`submit`), steps our team meanwhile, and collects the
opponent's commands (`result`). The child sees exactly the inputs the inline opponent would, in
the same order, so the match is the same frame for frame (tests/sim/test_opponent_process.py).

The child is started with fork where the platform has it (the compiled kernels the parent loaded
come along), else spawn. An opponent that raises in the child ends the match with that error; a
child that dies is reported as a RuntimeError, never a silent stop.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import traceback

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2

__all__ = ["OpponentProcess", "processes_worth_it"]


def processes_worth_it() -> bool:
    """Whether a second process can run beside this one (more than one usable core)."""
    try:
        return len(os.sched_getaffinity(0)) > 1
    except AttributeError:  # no affinity API (macOS, Windows)
        return (os.cpu_count() or 1) > 1


def _serve(conn, kind: str, color: int, field: FieldGeometry, seed: int, delay: int) -> None:
    from smallsize.sim.opponents import make_opponent

    try:
        opponent = make_opponent(kind, color, field, seed=seed, perception_delay=delay)
        failed = None
    except Exception:  # reported with the first frame's answer
        opponent, failed = None, traceback.format_exc()
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        if failed is not None:
            conn.send(("error", failed))
            return
        truth, ref_bytes = msg
        try:
            # A new message each frame: the opponent may keep them (its perception delay).
            ref = None if ref_bytes is None else referee_pb2.Referee.FromString(ref_bytes)
            conn.send(("ok", tuple(opponent.step(truth, ref))))
        except Exception:  # the opponent's own failure: hand it to the match
            conn.send(("error", traceback.format_exc()))
            return


class OpponentProcess:
    """`make_opponent(kind, color, field, seed, perception_delay)`, stepped in a child process."""

    def __init__(
        self, kind: str, color: int, field: FieldGeometry, seed: int = 0, perception_delay: int = 0
    ) -> None:
        method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(method)
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_serve,
            args=(child, kind, color, field, seed, perception_delay),
            name=f"opponent-{kind}",
            daemon=True,
        )
        self._proc.start()
        child.close()
        self._waiting = False

    def submit(self, truth, referee) -> None:
        """Hand over this frame's simulator state and referee message (or None)."""
        if self._waiting:
            raise RuntimeError("the previous frame's commands were not collected")
        ref_bytes = None if referee is None else referee.SerializeToString()
        try:
            self._conn.send((truth, ref_bytes))
        except (BrokenPipeError, OSError) as exc:
            raise RuntimeError(f"the opponent process is gone ({exc})") from exc
        self._waiting = True

    def result(self) -> tuple:
        """The opponent's commands for the frame last submitted."""
        try:
            status, value = self._conn.recv()
        except (EOFError, OSError) as exc:
            code = self._proc.exitcode
            raise RuntimeError(f"the opponent process died (exit code {code})") from exc
        finally:
            self._waiting = False
        if status == "error":
            raise RuntimeError(f"the opponent failed in its process:\n{value}")
        return value

    def step(self, truth, referee) -> tuple:
        """submit + result: the inline opponent's step (no overlap)."""
        self.submit(truth, referee)
        return self.result()

    def close(self) -> None:
        if self._proc.is_alive():
            with contextlib.suppress(BrokenPipeError, OSError):
                self._conn.send(None)
            self._proc.join(timeout=2.0)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join(timeout=2.0)
        self._conn.close()

    def __enter__(self) -> OpponentProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
