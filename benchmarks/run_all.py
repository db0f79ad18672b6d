"""Run every benchmark in this folder and print one table of ratios to same-run baselines.

Usage: ``python benchmarks/run_all.py [--json OUT.json]`` (``make bench`` runs it).
Each ``bench_*.py`` exposes ``run()`` returning a dict or a list of dicts with at least
``name``, ``ratio`` and the baseline it was divided by. Timings are wall time, best of
several repeats, on whatever machine runs this: compare ratios, not seconds.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _common import machine  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    results = []
    for path in sorted(HERE.glob("bench_*.py")):
        mod = importlib.import_module(path.stem)
        out = mod.run()
        results += out if isinstance(out, list) else [out]
    print(f"machine: {machine()}")
    for r in results:
        seconds = r.get("seconds", r.get("per_sample_s"))
        print(f"{r['name']:<55} {seconds * 1e3:10.3f} ms   ratio {r['ratio']:10.2f}")
    if args.json:
        args.json.write_text(json.dumps({"machine": machine(), "results": results}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
