"""Risk assessors on point images whose obstacles are known by construction."""

import numpy as np
import pytest

from simbench.algorithms.assessment import image_clusters, paper, top, top_depth
from simbench.algorithms.detection import PAPER_SCAN
from simbench.algorithms.risk import SafetyLevel, depth_thresholds

DEAD, SAFE_MIN = depth_thresholds(PAPER_SCAN.heave_range, PAPER_SCAN.draft_change,
                                  PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)


def _box_image(tops, seabed=0.45, face_rows=20):
    """(H, W, 3) points in P: a seabed at ``seabed`` m and, per (column, top depth), a box seen
    as a 30 x 30 px flat top and ``face_rows`` rows of vertical front face below it, 0.7 m
    ahead; columns 60 px apart (boxes 0.18 m apart in y)."""
    h, w = 120, 60 * len(tops) + 60
    v, u = np.mgrid[0:h, 0:w].astype(float)
    pts = np.stack([0.5 + 0.01 * v, 0.003 * (u - w / 2), np.full((h, w), seabed)], -1)
    for i, d in enumerate(tops):
        u0 = 45 + 60 * i
        pts[20:50, u0:u0 + 30, 2] = d                                 # the top
        face = np.linspace(d, seabed, face_rows + 1)[1:]
        pts[50:50 + face_rows, u0:u0 + 30, 2] = face[:, None]         # its front face
        pts[50:50 + face_rows, u0:u0 + 30, 0] = 0.5 + 0.01 * 50      # vertical: one range
    return pts


def _levels(assessment, n):
    """Level per box, by the box's top-left pixel's detection (SAFE if none)."""
    out = []
    for i in range(n):
        k = assessment.labels[30, 55 + 60 * i]
        out.append(SafetyLevel.SAFE if k < 0 else assessment.detections[k].level)
    return out


def test_top_grades_each_box_by_its_own_top():
    tops = [DEAD - 0.02, (DEAD + SAFE_MIN) / 2, SAFE_MIN + 0.02, DEAD - 0.005]
    got = top(_box_image(tops), params=PAPER_SCAN)
    assert _levels(got, 4) == [SafetyLevel.DEADZONE, SafetyLevel.SEMISAFE, SafetyLevel.SAFE,
                               SafetyLevel.DEADZONE]
    risky = [d for d in got.detections]
    assert sorted(round(d.d_ob_m, 6) for d in risky) == sorted(round(t, 6) for t in tops if t < SAFE_MIN)


def test_the_papers_mean_sits_below_the_top_and_can_grade_it_safer():
    """A top 1 cm inside DEADZONE over a front face: the mean over the cluster's non-SAFE
    points (top and upper face) is deeper than the top, and here crosses the threshold."""
    d = DEAD - 0.01
    pts = _box_image([d], face_rows=60)
    got_paper, got_top = paper(pts, params=PAPER_SCAN), top(pts, params=PAPER_SCAN)
    assert got_top.detections[0].d_ob_m == pytest.approx(d)
    assert got_paper.detections[0].d_ob_m > d + 0.01
    assert _levels(got_top, 1) == [SafetyLevel.DEADZONE]
    assert _levels(got_paper, 1) == [SafetyLevel.SEMISAFE]


def test_top_depth_skips_sparse_noise_above_the_top():
    rng = np.random.default_rng(1)
    d = np.concatenate([np.full(300, 0.12), 0.12 + rng.uniform(0, 0.05, 200),  # top + face
                        rng.uniform(0.02, 0.10, 8)])                            # noise above
    assert top_depth(d) == pytest.approx(0.12, abs=0.002)


def test_image_clusters_split_what_a_plan_view_grid_merges():
    """Two tops side by side 1 cm apart in y (one plan-view cell) but with a step of 6 cm in
    depth between them are two clusters in the image; a lone small patch is dropped."""
    pts = np.zeros((40, 80, 3))
    v, u = np.mgrid[0:40, 0:80]
    pts[..., 0], pts[..., 1] = 0.6 + 0.002 * v, 0.001 * u
    pts[..., 2] = np.where(u < 40, 0.10, 0.16)
    mask = np.ones(40 * 80, bool)
    labels = image_clusters(pts.reshape(-1, 3), mask, (40, 80), 0.03, 0.0, 40).reshape(40, 80)
    assert labels[0, 0] != labels[0, 79] and set(np.unique(labels)) == {0, 1}
    small = np.zeros(40 * 80, bool)
    small[:10] = True
    assert (image_clusters(pts.reshape(-1, 3), small, (40, 80), 0.03, 0.0, 40) == -1).all()


def test_no_risky_point_no_detection_and_nan_is_no_point():
    pts = _box_image([SAFE_MIN + 0.05])
    pts[:5] = np.nan
    for assessor in (paper, top):
        got = assessor(pts, params=PAPER_SCAN)
        assert got.detections == () and (got.labels == -1).all()
        assert got.labels.shape == pts.shape[:2]


def test_top_depth_of_a_rounded_cap_stays_at_its_pole():
    """A rock's cap (an ellipsoid seen from the side, pole 10 cm deep, radii 6 / 6 / 15 cm):
    the points fill its upper layer from the pole down, so the layer's median sits about a
    centimetre below the pole; top_depth reads within 3 mm of it (on the safe side of a
    threshold the median would cross)."""
    rng = np.random.default_rng(0)
    u = rng.uniform(0.0, 1.0, 4000)
    z = 0.10 + 0.15 * (1 - u)          # uniform in height over the upper 15 cm of the cap
    z = z[z < 0.10 + 0.15]
    got = top_depth(z)
    assert abs(got - 0.10) < 0.003
    assert np.median(z[z < 0.12]) - 0.10 > 0.008  # what a layer median would have read
    # a flat top under 2 mm noise: within 3 mm, never deeper than the top by more than 1 mm
    flat = 0.15 + rng.normal(0, 0.002, 500)
    assert -0.003 < top_depth(flat) - 0.15 < 0.001
