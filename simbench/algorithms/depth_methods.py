"""The built-in depth methods, each of the one plug-in type (docs/DESIGN.md, "Plug-in contracts"):

    method(points_w, rig, *, n_water, surface=None) -> points_w

points_w: stereo points (..., 3) in W (m) as the camera reports them (Eq. 1 on the left
camera's rays); rig: the ``StereoRig`` that saw them (its pose in W); n_water: refractive
index of the water; surface: the known water surface (a ``WaterSurface``), or None for flat
water at z = 0. Returns the method's true points (..., 3) in W (m), NaN where it gives none.
Registered in simbench's pyproject under the entry-point group ``simbench.depth_methods``.
"""

from __future__ import annotations

import numpy as np

from .camera import StereoRig, from_paper_frame, to_paper_frame
from .refraction import rectify_depth, rectify_exact


def raw(points_w, rig: StereoRig, *, n_water: float, surface=None) -> np.ndarray:
    """No correction: the stereo points as measured (what the paper's yellow scan uses)."""
    return np.array(points_w, dtype=float)


def eq5(points_w, rig: StereoRig, *, n_water: float, surface=None) -> np.ndarray:
    """The paper's correction (Eq. 2-5) in the level paper frame P of the rig's true pose:
    the apparent horizontal position is kept, the depth replaced by Eq. 5's (flat water;
    ``surface`` is ignored, as on the boat)."""
    p = to_paper_frame(points_w, rig)
    p[..., 2] = rectify_depth(p[..., 0], p[..., 1], p[..., 2], rig.height, n_water=n_water)
    return from_paper_frame(p, rig)


def exact(points_w, rig: StereoRig, *, n_water: float, surface=None) -> np.ndarray:
    """The exact inverse of the stereo forward model (``refraction.rectify_exact``) on flat
    water or the given ``surface``."""
    return rectify_exact(points_w, rig, n_water, surface)
