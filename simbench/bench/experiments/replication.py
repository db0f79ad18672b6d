"""The paper's Tables II and IV, Fig. 9 and 10 and the Obj_1 case study, recomputed from its
own published numbers with our implementation of Eq. 5, 10, 11 and Algorithm 1.

Pure computations here (SI inside, the paper's cm at the edges); ``replication_report``
writes tables, figures and ``summary.json``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from simbench.algorithms.draft import draft_change
from simbench.algorithms.refraction import rectify_depth
from simbench.algorithms.risk import SafetyLevel, assess

from simbench.bench.experiments import paper_data as pd

CM = 0.01


def mean_std_ratio(samples_cm: np.ndarray, truth_cm: np.ndarray):
    """Per benchmark: mean (cm), sample std with ddof = 1 (cm; NaN from a single sample, which
    has none), error ratio |mean - truth| / truth."""
    samples_cm = np.asarray(samples_cm, dtype=float)
    mean = samples_cm.mean(axis=1)
    std = (samples_cm.std(axis=1, ddof=1) if samples_cm.shape[1] > 1
           else np.full(samples_cm.shape[0], np.nan))
    return mean, std, np.abs(mean - truth_cm) / truth_cm


@dataclass(frozen=True)
class Table2:
    """Table II recomputed. Ratios as fractions; *_published are the paper's columns."""

    raw_mean: np.ndarray
    raw_std: np.ndarray
    raw_ratio: np.ndarray
    rect_mean: np.ndarray
    rect_std: np.ndarray
    rect_ratio: np.ndarray

    @property
    def raw_average(self) -> float:
        return float(self.raw_ratio.mean())

    @property
    def rect_average(self) -> float:
        return float(self.rect_ratio.mean())

    @property
    def improvement(self) -> float:
        """Mean raw ratio - mean rectified ratio (docs/DESIGN.md, "Truths and scores"), as a
        fraction."""
        return self.raw_average - self.rect_average


def table2() -> Table2:
    raw = mean_std_ratio(pd.TABLE2_RAW_CM, pd.BENCHMARK_CM)
    rect = mean_std_ratio(pd.TABLE2_RECT_CM, pd.BENCHMARK_CM)
    return Table2(*raw, *rect)


def recover_range(raw_cm: float, rect_cm: float, h_cm: float = pd.CAMERA_HEIGHT_CM,
                  n_water: float = pd.N_WATER) -> float:
    """Horizontal range (cm) at which Eq. 5 turns ``raw_cm`` into ``rect_cm`` (Eq. 5 inverted).

    Eq. 5 grows monotonically with range from n * raw at the nadir, so the root is unique
    when rect > n * raw; NaN otherwise.
    """
    def f(r_cm):
        return rectify_depth(r_cm * CM, 0.0, raw_cm * CM, h_cm * CM, n_water=n_water) / CM - rect_cm

    if f(0.0) >= 0:
        return float("nan")
    hi = 1.0
    while f(hi) < 0:
        hi *= 2.0
    return float(brentq(f, 0.0, hi, xtol=1e-12))


def recovered_ranges() -> np.ndarray:
    """Table II's samples -> horizontal range (cm), shape (7, 3)."""
    return np.vectorize(recover_range)(pd.TABLE2_RAW_CM, pd.TABLE2_RECT_CM)


def eq10_cm(ranges_cm, raw_cm, beta_deg: float, h_cm: float = pd.CAMERA_HEIGHT_CM,
            n_water: float = pd.N_WATER) -> np.ndarray:
    """Eq. 10 (cm) for apparent depths at the given horizontal ranges, boat rotated by beta."""
    out = rectify_depth(np.asarray(ranges_cm) * CM, 0.0, np.asarray(raw_cm) * CM, h_cm * CM,
                        beta=np.radians(beta_deg), n_water=n_water)
    return out / CM


@dataclass(frozen=True)
class Table4Column:
    """One beta of Table IV: computed and published samples (cm) and their statistics."""

    beta_label_deg: int       # the paper's column label
    beta_used_deg: float      # the beta put into Eq. 10 as printed
    samples: np.ndarray
    published: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    ratio: np.ndarray
    mean_error: np.ndarray    # mean with rotation - mean rectified without (cm)

    @property
    def max_abs_diff(self) -> float:
        return float(np.abs(self.samples - self.published).max())


def table4(sign: int = -1, ranges_cm: np.ndarray | None = None) -> tuple[Table4Column, ...]:
    """Table IV from the recovered ranges. ``sign = -1`` feeds Eq. 10 the opposite of the
    column's label (the reading that matches the published table), +1 the label as printed."""
    ranges_cm = recovered_ranges() if ranges_cm is None else ranges_cm
    base = eq10_cm(ranges_cm, pd.TABLE2_RAW_CM, 0.0).mean(axis=1)
    cols = []
    for label in (-5, 5):
        samples = eq10_cm(ranges_cm, pd.TABLE2_RAW_CM, sign * label)
        mean, std, ratio = mean_std_ratio(samples, pd.BENCHMARK_CM)
        cols.append(Table4Column(label, float(sign * label), samples, pd.TABLE4_CM[label],
                                 mean, std, ratio, mean - base))
    return tuple(cols)


def table4_rounding_check(steps: int = 11) -> float:
    """Largest, over Table IV's cells, of the smallest |Eq. 10 - published| (cm) reachable when
    Table II's raw and rectified inputs move within their +-0.05 cm print rounding (sign
    flipped as in ``table4``). Below 0.005 cm means every cell is reproduced to its own
    printed precision."""
    offsets = np.linspace(-0.05, 0.05, steps)
    dr, dz = (a.ravel() for a in np.meshgrid(offsets, offsets))
    worst = 0.0
    for (i, j), raw in np.ndenumerate(pd.TABLE2_RAW_CM):
        rng = np.array([recover_range(raw + a, pd.TABLE2_RECT_CM[i, j] + b) for a, b in zip(dr, dz)])
        for label in (-5, 5):
            diff = np.abs(eq10_cm(rng, raw + dr, -label) - pd.TABLE4_CM[label][i, j])
            worst = max(worst, float(np.nanmin(diff)))
    return worst


def fig10_curve(betas_deg: np.ndarray) -> np.ndarray:
    """Rectified-depth change (cm) against rotation beta (Fig. 10: h 8.5 cm, apparent depth
    15 cm, range 70 cm): Eq. 10 at beta minus Eq. 5."""
    f = pd.FIG10
    ref = eq10_cm(f["range_cm"], f["apparent_depth_cm"], 0.0, f["h_cm"])
    return eq10_cm(f["range_cm"], f["apparent_depth_cm"], betas_deg, f["h_cm"]) - ref


@dataclass(frozen=True)
class CaseStudy:
    """Section V-D's Obj_1: clearance (cm) and level for the raw and rectified depths."""

    draft_change_cm: float
    raw_clearance_cm: float
    raw_level: SafetyLevel
    rect_clearance_cm: float
    rect_level: SafetyLevel


def obj1_case() -> CaseStudy:
    o = pd.OBJ1
    d_change = draft_change(pd.USV_LENGTH_M, pd.USV_WIDTH_M, np.radians(5), np.radians(5))
    args = (o["heave_range_cm"] * CM, d_change, o["draft_cm"] * CM, o["safety_coefficient"])

    def graded(depth_cm):
        clear = depth_cm - o["heave_range_cm"] - d_change / CM
        return clear, assess(depth_cm * CM, *args)

    raw, rect = graded(o["raw_cm"]), graded(o["rectified_cm"])
    return CaseStudy(d_change / CM, *raw, *rect)
