"""Peak memory and speed of ``simbench generate`` for two durations, each in a fresh process.

Usage: ``python benchmarks/dataset_memory.py [--durations 10 60] [--fps 1] [--resolution 848 480]
[--spp 4] [--json OUT.json]``. Not part of ``run_all.py`` (a 60 s dataset renders for minutes).

For each duration it reports the child's peak RSS (ru_maxrss), frames per minute and the
split between simulation, rendering (+ truth) and writing, plus, as the same-run baseline,
the peak RSS of holding the whole run in memory (``simulate`` + ``write_euroc_imu``, no
rendering), which is what the generator did before it streamed. Flat memory means the
streaming peak barely moves with the duration while the baseline grows.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine  # noqa: E402

GENERATE = """
import json, resource, sys
from simbench.bench.datasets.writer import GenerateConfig, GenerationTimes, generate
cfg = GenerateConfig(preset="harbor", duration_s={d}, fps={fps}, resolution=({w}, {h}), spp={spp})
times = GenerationTimes()
generate(cfg, sys.argv[1], progress=False, times=times)
print(json.dumps({{"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                   "frames": times.frames_rendered, "simulation_s": times.simulation_s,
                   "rendering_s": times.rendering_s, "writing_s": times.writing_s}}))
"""

WHOLE = """
import json, resource, sys
from simbench.bench.motion.simulate import simulate, write_euroc_imu
from simbench.scenes.presets import get_preset
write_euroc_imu(sys.argv[1], simulate(get_preset("harbor"), {d}, 0))
print(json.dumps({{"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""

STREAM = """
import json, resource, sys
from simbench.bench.datasets.euroc_imu import EurocImuWriter
from simbench.bench.motion.simulate import SimStream
from simbench.scenes.presets import get_preset
sim = SimStream(get_preset("harbor"), {d}, 0)
with EurocImuWriter(sys.argv[1], sim.axes) as w:
    for p in sim:
        w.add(p.trajectory, p.streams)
    w.close()
print(json.dumps({{"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""


def _child(code: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", code, str(Path(tmp) / "ds")], check=True,
                             capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--durations", type=float, nargs="+", default=[10.0, 60.0])
    ap.add_argument("--fps", type=float, default=1.0)
    ap.add_argument("--resolution", type=int, nargs=2, default=[848, 480])
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    w, h = args.resolution
    rows = []
    for d in args.durations:
        gen = _child(GENERATE.format(d=d, fps=args.fps, w=w, h=h, spp=args.spp))
        total = gen["simulation_s"] + gen["rendering_s"] + gen["writing_s"]
        rows.append({"duration_s": d, "generate_peak_mb": gen["peak_mb"],
                     "imu_streamed_peak_mb": _child(STREAM.format(d=d))["peak_mb"],
                     "imu_whole_peak_mb": _child(WHOLE.format(d=d))["peak_mb"],
                     "frames": gen["frames"], "frames_per_min": 60 * gen["frames"] / total,
                     "simulation_s": gen["simulation_s"], "rendering_s": gen["rendering_s"],
                     "writing_s": gen["writing_s"]})
    print(f"machine: {machine()}; harbor, {args.fps:g} fps, {w}x{h}, spp {args.spp}")
    print(f"{'duration':>9} {'generate peak':>14} {'IMU streamed':>13} {'IMU whole':>10} "
          f"{'frames/min':>11} {'sim s':>7} {'render s':>9} {'write s':>8}")
    for r in rows:
        print(f"{r['duration_s']:>8g}s {r['generate_peak_mb']:>11.0f} MB {r['imu_streamed_peak_mb']:>10.0f} MB "
              f"{r['imu_whole_peak_mb']:>7.0f} MB {r['frames_per_min']:>11.1f} {r['simulation_s']:>7.1f} "
              f"{r['rendering_s']:>9.1f} {r['writing_s']:>8.1f}")
    first, last = rows[0], rows[-1]
    print(f"peak ratio {last['duration_s']:g} s / {first['duration_s']:g} s: generate "
          f"{last['generate_peak_mb'] / first['generate_peak_mb']:.3f}, IMU streamed "
          f"{last['imu_streamed_peak_mb'] / first['imu_streamed_peak_mb']:.3f}, IMU whole (baseline) "
          f"{last['imu_whole_peak_mb'] / first['imu_whole_peak_mb']:.3f}")
    if args.json:
        args.json.write_text(json.dumps({"machine": machine(), "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
