"""A depth method of simbench's plug-in type: Eq. 5 with another refractive index.

    method(points_w, rig, *, n_water, surface=None) -> points_w

It ignores the ``n_water`` the bench passes (the simulator's physical index) and uses its
own, as a user with a mis-calibrated index would.
"""

from simbench.algorithms.camera import from_paper_frame, to_paper_frame
from simbench.algorithms.refraction import rectify_depth

N_WATER_EXAMPLE = 1.30
"""The refractive index this method assumes."""


def eq5_n130(points_w, rig, *, n_water, surface=None):
    """Eq. 5 with n = N_WATER_EXAMPLE in the rig's level paper frame; stereo points (..., 3)
    in W (m) -> corrected points (..., 3) in W (m)."""
    p = to_paper_frame(points_w, rig)
    p[..., 2] = rectify_depth(p[..., 0], p[..., 1], p[..., 2], rig.height, n_water=N_WATER_EXAMPLE)
    return from_paper_frame(p, rig)
