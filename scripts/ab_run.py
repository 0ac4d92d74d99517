"""Two `vinsect` binaries against each other as whole `vinsect run` processes
(docs/performance.md, the within-stroke section).

    python3 scripts/ab_run.py OLD_BINARY NEW_BINARY [--rounds 40] [-- RUN ARGUMENTS]

Each round runs both, the order alternating, each into an output folder of its own (so each
replaces its own previous set, as repeated runs do); printed: the median wall-clock time of
each and the median and quartiles of the per-round ratio NEW / OLD. On a machine whose speed
drifts by tens of per cent within minutes, only the paired ratio means anything.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

# What follows `--` goes to `vinsect run` as it is (argparse would take `--mode` for one of
# this script's options once the positionals are filled).
argv = sys.argv[1:]
run_args = argv[argv.index("--") + 1:] if "--" in argv else []
own = argv[:argv.index("--")] if "--" in argv else argv
parser = argparse.ArgumentParser()
parser.add_argument("old")
parser.add_argument("new")
parser.add_argument("--rounds", type=int, default=40)
args = parser.parse_args(own)
args.run_args = run_args


def run(binary: str, out: str) -> float:
    t = time.perf_counter()
    subprocess.run([binary, "run", "--out", out, *args.run_args], stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t


with tempfile.TemporaryDirectory() as d:
    out_old, out_new = os.path.join(d, "old"), os.path.join(d, "new")
    # One of each first: the page cache and both output folders warm.
    run(args.old, out_old)
    run(args.new, out_new)
    t_old, t_new, ratios = [], [], []
    for i in range(args.rounds):
        if i % 2 == 0:
            a = run(args.old, out_old)
            b = run(args.new, out_new)
        else:
            b = run(args.new, out_new)
            a = run(args.old, out_old)
        t_old.append(a)
        t_new.append(b)
        ratios.append(b / a)
ratios.sort()
n = len(ratios)
print(f"old median {statistics.median(t_old) * 1e3:.1f} ms, new median "
      f"{statistics.median(t_new) * 1e3:.1f} ms, new / old over {n} paired rounds: median "
      f"{statistics.median(ratios):.3f} (quartiles {ratios[n // 4]:.3f}-{ratios[3 * n // 4]:.3f})")
