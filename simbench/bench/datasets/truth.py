"""The truth a dataset ships beside its frames, so a user scoring a detector needs no simulator:

- ``objects.json``: every obstacle of the layout: id, class, shape, size, position and yaw in
  W, top and bottom z, and the top's depth below the mean water level (negative: above it);
- ``mav0/motion0/data.csv``, one row per frame: the hull's physical truths over the
  ``WINDOW_S`` window ending at the frame (``bench.motion.truth``, docs/DESIGN.md,
  "Truths and scores"): heave range of the centre of flotation (in full, and band-passed to the
  preset's wave band over the window), deepest keel corner's depth (dynamic draft), its excursion
  over the rest draft, and the rotation-only keel-corner drop (draft change);
- ``mav0/obstacles0/data.csv``, one row per frame and obstacle in view (at least
  ``chain.scans.MIN_HIT_PIXELS`` pixels of the frame's id image): its pixel count, top depth,
  true clearance (top depth minus the true dynamic draft) and true level under the paper's
  thresholds and safety coefficient (``chain.scoring.true_obstacle_levels`` with the true
  draft excursion), the same grading the bench scores against.

The window truth is computed from the trajectory as the run is streamed (a rolling buffer of
the last window), so memory stays flat in the duration; the band-pass is over the window
alone (the scoring code filters the whole run; the in-band figure differs at the edges).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from simbench.algorithms.risk import SafetyLevel
from simbench.bench.chain.scans import MIN_HIT_PIXELS, PAPER_SCAN
from simbench.bench.chain.scoring import true_obstacle_levels
from simbench.bench.motion.truth import MotionTruth, preset_wave_band_hz, window_truth

WINDOW_S = 2.0
"""The window (s) ending at each frame over which the motion truths are taken (the demo's)."""
SHAPES = {"box": "box", "rock": "ellipsoid", "stone": "ellipsoid", "pillar": "cylinder"}
"""Each obstacle class's shape (``scenes.layout``: what ``size`` means for it)."""
SIZE_MEANS = {"box": "full extents (x, y, z)", "ellipsoid": "radii (x, y, z)",
              "cylinder": "(radius, radius, height)"}
MOTION_HEADER = ("#timestamp [ns],window_s,heave_range_m,heave_range_band_m,dynamic_draft_m,"
                 "draft_excursion_m,draft_change_m")
OBSTACLES_HEADER = "#timestamp [ns],obstacle_id,pixels,top_depth_m,clearance_m,true_level"


def objects_document(layout) -> dict:
    """``objects.json``: the layout's obstacles in W (m, rad)."""
    return {"frame": "W: x forward, y left, z up, z = 0 the mean water level, origin the "
                     "camera's foot at rest (docs/DESIGN.md, Frames and units)", "units": "m, rad",
            "obstacles": [{"id": o.obj_id, "class": o.kind, "shape": SHAPES[o.kind],
                           "size_m": list(o.size), "size_means": SIZE_MEANS[SHAPES[o.kind]],
                           "center_m": list(o.center), "yaw_rad": o.yaw, "top_z_m": o.top_z,
                           "bottom_z_m": o.bottom_z, "top_depth_m": -o.top_z,
                           "underwater": o.bottom_z < 0}
                          for o in layout.obstacles]}


class MotionWindow:
    """The last WINDOW_S (plus a margin) of a streamed trajectory, and its truths."""

    def __init__(self, preset, hull):
        self.band_hz = preset_wave_band_hz(preset)
        self.hull = hull
        self._t = np.empty(0)
        self._p = np.empty((0, 3))
        self._q = np.empty((0, 4))

    def add(self, trajectory) -> None:
        """Append a piece (its t (s), body position (m, W) and quaternion) and drop what no
        frame of this piece can need: samples older than WINDOW_S before the piece starts
        (the piece's frames ask for windows ending anywhere inside it)."""
        if trajectory.t.size == 0:
            return
        self._t = np.concatenate([self._t, trajectory.t])
        self._p = np.concatenate([self._p, trajectory.position])
        self._q = np.concatenate([self._q, trajectory.quaternion])
        keep = self._t > trajectory.t[0] - 1.5 * WINDOW_S
        self._t, self._p, self._q = self._t[keep], self._p[keep], self._q[keep]

    def truth(self, t_s: float) -> MotionTruth:
        """The truths over (t_s - WINDOW_S, t_s] (a shorter window at the start of the run)."""
        return window_truth(self._t, self._p, self._q, self.hull, t_s, WINDOW_S,
                            band_hz=self.band_hz)


def motion_row(ns: int, m: MotionTruth) -> str:
    return (f"{ns},{WINDOW_S:g},{m.heave_range:.9g},{m.heave_range_band:.9g},"
            f"{m.dynamic_draft:.9g},{m.draft_excursion:.9g},{m.draft_change:.9g}")


def obstacle_rows(ns: int, object_ids: np.ndarray, layout, m: MotionTruth) -> list[str]:
    """Rows for the obstacles in view in a frame's id image, graded on the frame's truth."""
    counts = np.bincount(np.asarray(object_ids, np.int64).ravel())
    levels = true_obstacle_levels(layout, replace(PAPER_SCAN, heave_range=0.0,
                                                  draft_change=m.draft_excursion))
    rows = []
    for o in layout.obstacles:
        pixels = int(counts[o.obj_id]) if o.obj_id < counts.size else 0
        if pixels < MIN_HIT_PIXELS:
            continue
        level = levels.get(o.obj_id, SafetyLevel.DEADZONE)  # a dry obstacle: always in the way
        rows.append(f"{ns},{o.obj_id},{pixels},{-o.top_z:.9g},{-o.top_z - m.dynamic_draft:.9g},"
                    f"{level.name}")
    return rows
