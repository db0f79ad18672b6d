"""Three-level collision risk of an underwater obstacle (Algorithm 1, lines 14-21; Sec. IV-C).

The clearance under the hull is the obstacle's rectified depth minus the heave range R_h and
the rotation-induced draft change D_change. At or below the draft D_draft the hull hits it
(DEADZONE); at or above S_c * D_draft it is safe (SAFE); in between, measurement error could
still bring a collision (SEMISAFE).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

NO_MEASUREMENT = -1
"""Level written where the depth is NaN (no measurement) in array results."""


class SafetyLevel(IntEnum):
    """Algorithm 1's safety levels, ordered so that min() is the worst."""

    DEADZONE = 0
    SEMISAFE = 1
    SAFE = 2


def clearance(depth, heave_range, draft_change) -> float | np.ndarray:
    """Water under the obstacle's top once heave and rotation are allowed for (Alg. 1 l. 14).

    depth: rectified obstacle depth D_ob below the mean water surface, m, paper frame P; NaN ok.
    heave_range: heave range R_h, m, finite, >= 0 (Eq. 9).
    draft_change: rotation-induced draft change D_change, m, finite, >= 0 (Eq. 11).
    returns: D_ob - R_h - D_change, m; float for scalars, else broadcast array.
    """
    heave_range = _checked("heave_range", heave_range, 0.0, False, "m")
    draft_change = _checked("draft_change", draft_change, 0.0, False, "m")
    out = np.asarray(depth, dtype=float) - heave_range - draft_change
    return float(out) if out.ndim == 0 else out


def assess(depth, heave_range, draft_change, draft, safety_coefficient):
    """Safety level of each obstacle (Algorithm 1, lines 14-21); inputs broadcast.

    depth: rectified obstacle depth D_ob below the mean water surface, m, paper frame P.
    heave_range: heave range R_h, m, finite, >= 0 (Eq. 9).
    draft_change: rotation-induced draft change D_change, m, finite, >= 0 (Eq. 11).
    draft: hull draft D_draft at rest, m, finite, > 0.
    safety_coefficient: user-defined S_c, dimensionless, finite, >= 1.
    returns: for all-scalar input a SafetyLevel (a NaN depth raises ValueError); otherwise an
        int8 array of SafetyLevel values, NO_MEASUREMENT (-1) where depth is NaN. With
        c = clearance: c <= D_draft is DEADZONE, c >= S_c * D_draft is SAFE, else SEMISAFE
        (with S_c = 1, c == D_draft is DEADZONE: the collision test comes first).
    """
    c = np.asarray(clearance(depth, heave_range, draft_change))
    draft = _checked("draft", draft, 0.0, True, "m")
    s_c = _checked("safety_coefficient", safety_coefficient, 1.0, False)
    levels = _levels(c, draft, s_c)
    if levels.ndim == 0:
        return _scalar_level(levels, depth)
    return levels


def depth_thresholds(heave_range, draft_change, draft, safety_coefficient) -> tuple[float, float]:
    """(deepest DEADZONE depth, shallowest SAFE depth) in m, the depths at which ``assess``
    changes level: D_draft + R_h + D_change and S_c D_draft + R_h + D_change (inputs as there)."""
    allowance = float(clearance(0.0, heave_range, draft_change))
    return float(draft) - allowance, float(safety_coefficient) * float(draft) - allowance


def _levels(c: np.ndarray, draft: np.ndarray, s_c: np.ndarray) -> np.ndarray:
    """int8 levels from clearance c; DEADZONE wins when S_c = 1; NO_MEASUREMENT where c is NaN."""
    levels = np.where(c >= s_c * draft, SafetyLevel.SAFE, SafetyLevel.SEMISAFE)
    levels = np.where(c <= draft, SafetyLevel.DEADZONE, levels).astype(np.int8)
    return np.where(np.isnan(c), np.int8(NO_MEASUREMENT), levels)


def _scalar_level(level: np.ndarray, depth) -> SafetyLevel:
    """The SafetyLevel of a 0-d result; a NaN depth has none."""
    if level == NO_MEASUREMENT:
        raise ValueError(f"depth must be a number in m for a scalar assessment, got {depth}")
    return SafetyLevel(int(level))


def _checked(name: str, value, low: float, strict: bool, unit: str = "") -> np.ndarray:
    """value as a float array after checking every element is finite and >= low (> if strict)."""
    array = np.asarray(value, dtype=float)
    ok = np.isfinite(array) & ((array > low) if strict else (array >= low))
    if not np.all(ok):
        rule = f"{'>' if strict else '>='} {low:g}{' ' + unit if unit else ''}"
        raise ValueError(f"{name} must be finite and {rule}, got {value}")
    return array
