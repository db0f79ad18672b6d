"""An example risk assessor: the paper's clusters graded by the MEDIAN depth of their points
(D_ob less pulled by a few deep face or seabed points than the paper's mean), built on
simbench's public ``graded_clusters``."""

import numpy as np

from simbench.algorithms.assessment import graded_clusters


def median_depth(points_p, *, params):
    """points_p: a method's corrected points (H, W, 3) in P (m); params: ScanParams with the
    boat's R_h and D_change -> Assessment (simbench.algorithms.assessment)."""
    return graded_clusters(points_p, params, np.median)
