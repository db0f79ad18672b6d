"""Plug-ins named by "module:function" in tests, and a third-party experiment kind."""

from pathlib import Path
from typing import Literal

import numpy as np

from simbench.bench.config import Frozen
from simbench.bench.registry import ExperimentKind
from simbench.io import write_json


def deeper_by_10pct(points_w, rig, *, n_water, surface=None):
    """A biased depth method: every point 10 % deeper below the water than measured."""
    p = np.array(points_w, dtype=float)
    p[..., 2] = np.where(p[..., 2] < 0, 1.1 * p[..., 2], p[..., 2])
    return p


def drops_points(points_w, rig, *, n_water, surface=None):
    """Breaks the contract: returns one point fewer than given."""
    return np.asarray(points_w)[1:]


NOT_CALLABLE = 3


class ToyConfig(Frozen):
    kind: Literal["toy"] = "toy"
    name: str = "toy"
    seed: int = 0
    value: float = 1.0


def run_toy(cfg, out: Path, ctx) -> dict:
    write_json(out / "toy.json", {"value": cfg.value})
    return {"twice": 2 * cfg.value}


TOY = ExperimentKind(config="tests.bench.plugin_fixtures:ToyConfig",
                     runner="tests.bench.plugin_fixtures:run_toy", writes=("toy.json",))


def _exact_scaled(points_w, rig, n_water, factor):
    from simbench.algorithms.camera import from_paper_frame, to_paper_frame
    from simbench.algorithms.depth_methods import exact

    p = to_paper_frame(exact(points_w, rig, n_water=n_water), rig)
    p[..., 2] = np.where(p[..., 2] > 0, factor * p[..., 2], p[..., 2])
    return from_paper_frame(p, rig)


def exact_shallow_10pct(points_w, rig, *, n_water, surface=None):
    """The exact inverse, then every underwater depth x 0.9 (biased shallow)."""
    return _exact_scaled(points_w, rig, n_water, 0.9)


def exact_deep_10pct(points_w, rig, *, n_water, surface=None):
    """The exact inverse, then every underwater depth x 1.1 (biased deep)."""
    return _exact_scaled(points_w, rig, n_water, 1.1)


def exact_deep_20pct(points_w, rig, *, n_water, surface=None):
    """The exact inverse, then every underwater depth x 1.2 (biased deep)."""
    return _exact_scaled(points_w, rig, n_water, 1.2)


def exact_paraxial_shallow(points_w, rig, *, n_water, surface=None):
    """The exact inverse, then every underwater depth / 1.333 (the apparent depth's paraxial
    shallowing applied twice)."""
    return _exact_scaled(points_w, rig, n_water, 1 / 1.333)


def eq5_n130(points_w, rig, *, n_water, surface=None):
    """Eq. 5 with a wrong refractive index n = 1.30."""
    from simbench.algorithms.depth_methods import eq5

    return eq5(points_w, rig, n_water=1.30)


def constant_2mm(acc, gyro, fs):
    """A heave 'estimator' that ignores the IMU: always 2 mm (a naive reference)."""
    return 0.002


SEEN = []
"""What ``recording_method`` was given: (left camera centre in its W, rotation, surface)."""


def recording_method(points_w, rig, *, n_water, surface=None):
    """Records the rig and surface it is given; returns the points unchanged."""
    SEEN.append((rig.left.center.copy(), rig.left.rotation.copy(), surface))
    return np.array(points_w, dtype=float)


def stereo_bm(left, right):
    """OpenCV's block matcher (cv2.StereoBM), a plain reference matcher: disparity (H, W)
    float32 px, NaN = invalid, of a rectified 8-bit pair (H, W) (``matcher(left, right)``).

    Settings (px): 128 disparities (0..127, as the built-in SGBM), 15 x 15 blocks, OpenCV's
    speckle filter as in its stereo_match sample and as the built-in SGBM's (regions of under
    100 px whose disparity varies by at most 2 px are dropped; StereoBM takes that range in
    1/16 px: 32), everything else OpenCV's defaults (x-Sobel prefilter of 9 px capped at 31,
    texture threshold 10, uniqueness 15 %, no left-right check). It searches along rows only:
    the through-water vertical disparity (~3 px on the 38 cm top at 848x480) defeats it.
    OpenCV returns 16 x the disparity (int16, 4 fractional bits): divided by 16 here; its
    invalid value (minDisparity - 1) * 16, which also fills the unsearchable left border of
    numDisparities + blockSize // 2 columns, becomes NaN.
    """
    import cv2

    left, right = np.asarray(left), np.asarray(right)
    if left.shape != right.shape or left.ndim != 2 or left.dtype != np.uint8:
        raise ValueError("left and right must be 8-bit mono images of the same shape (H, W)")
    bm = cv2.StereoBM_create(numDisparities=128, blockSize=15)
    bm.setSpeckleWindowSize(100)
    bm.setSpeckleRange(32)
    disp = bm.compute(left, right).astype(np.float32) / 16.0
    disp[disp < bm.getMinDisparity()] = np.nan
    return disp


# --- an out-of-tree preset, layout and output format (registered by entry point in tests)

def _calm_harbor():
    from dataclasses import replace

    from simbench.scenes.presets import PRESETS

    return replace(PRESETS["harbor-v2"], name="harbor-glass", hs=0.0005)


CALM_HARBOR = _calm_harbor()
"""A preset: the harbor with glassy water (Hs 0.5 mm)."""


def one_box_layout(seed):
    """A layout: one box whose top is 12 cm deep, 0.6 m ahead (the seed only sets its look)."""
    from simbench.scenes.layout import benchmark_layout

    return benchmark_layout([0.12], [0.6], [0.0], seed=seed)


def write_listing(dataset, out):
    """An output format's writer: the dataset's file names, one per line, into ``out``."""
    names = sorted(p.relative_to(dataset).as_posix() for p in Path(dataset).rglob("*") if p.is_file())
    Path(out).write_text("\n".join(names) + "\n")
    return Path(out)


def _listing_format():
    from simbench.bench.datasets.formats import OutputFormat

    return OutputFormat("tests.bench.plugin_fixtures:write_listing", ".txt", "file listing", ())


LISTING = _listing_format()
