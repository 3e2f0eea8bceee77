"""Play seeded matches in parallel and print the match table (wins, goals, fouls, passes, the
seed paper's Fig. 10 goal kinds).

    python tools/match_table.py --opponents wall,naive --seeds 1-20 --half 300 --workers 2
    python tools/match_table.py --read out/table.jsonl      # the table of saved results

Each match is `run_match(MatchConfig(opponent, seed, half_s))`, the same code path as
`smallsize match --opponent X --seed N --half H --json --quiet --no-log`; one JSON line per match
goes to --out as it finishes (the team is deterministic per seed, so matches may run in parallel;
the opponent stays in the worker's process: the workers already use the cores).
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path


def play(job: tuple[str, int, float]) -> dict:
    from smallsize.sim.match import MatchConfig, run_match

    opponent, seed, half = job
    s = run_match(
        MatchConfig(opponent=opponent, seed=seed, half_s=half, opponent_process=False)
    ).summary
    keep = ("score", "goals", "passes", "fouls", "possession", "sim_seconds", "wall_seconds")
    return {"opponent": opponent, "seed": seed, "half": half, **{k: s.get(k) for k in keep}}


def seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def table(rows: list[dict]) -> str:
    lines = []
    by = collections.defaultdict(list)
    for r in rows:
        by[r["opponent"]].append(r)
    for opp, rs in sorted(by.items()):
        rs.sort(key=lambda r: r["seed"])
        won = drawn = lost = gf = ga = 0
        fouls, passes, kinds = collections.Counter(), collections.Counter(), collections.Counter()
        for r in rs:
            us, them = r["score"]["smallsize"], r["score"][opp]
            gf, ga = gf + us, ga + them
            won, drawn, lost = won + (us > them), drawn + (us == them), lost + (us < them)
            fouls.update(r["fouls"]["smallsize"])
            passes.update(r["passes"]["smallsize"])
            ours = [g for g in r["goals"] if g["team"] == "smallsize"]
            kinds.update((g["situation"], g["kind"]) for g in ours)
        n = len(rs)
        lines += [
            f"{opp}, seeds {','.join(str(r['seed']) for r in rs)}, halves {rs[0]['half']:g} s:",
            f"  won {won} drawn {drawn} lost {lost}, goals {gf}:{ga}, "
            f"our fouls {sum(fouls.values()) / n:.2f}/match {dict(fouls)}",
            "  per match: " + " ".join(f"{r['score']['smallsize']}:{r['score'][opp]}" for r in rs),
            f"  passes: {dict(passes)}",
            "  goals: " + ", ".join(f"{a} / {b} {c}" for (a, b), c in sorted(kinds.items())),
            f"  wall s/match {sum(r['wall_seconds'] for r in rs) / n:.1f}, "
            f"sim s/match {sum(r['sim_seconds'] for r in rs) / n:.1f}",
        ]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--opponents", default="wall,naive")
    ap.add_argument("--seeds", default="1-20", help="e.g. 1-20 or 0,3,5-7")
    ap.add_argument("--half", type=float, default=300.0, help="s of play per half")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("out/match_table.jsonl"))
    ap.add_argument("--read", type=Path, help="print the table of a saved results file")
    args = ap.parse_args(argv)
    if args.read:
        print(table([json.loads(x) for x in args.read.read_text().splitlines() if x.strip()]))
        return 0
    jobs = [(o, s, args.half) for o in args.opponents.split(",") for s in seeds(args.seeds)]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    rows = []
    with ProcessPoolExecutor(args.workers) as ex, args.out.open("a") as out:
        for fut in as_completed([ex.submit(play, j) for j in jobs]):
            row = fut.result()
            rows.append(row)
            out.write(json.dumps(row) + "\n")
            out.flush()
            print(f"{row['opponent']} {row['seed']}: {row['score']}", file=sys.stderr)
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
