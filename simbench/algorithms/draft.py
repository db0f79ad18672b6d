"""Rotation-induced draft change of the hull (paper Eq. 11, Section IV-B).

A hull of length L and width W pitched by ``pitch`` lowers its bow or stern by L/2 |sin pitch|;
rolled by ``roll`` it lowers one side by W/2 |sin roll|. Algorithm 1 (line 13) takes the larger
as D_change. The paper labels L/2 sin(Pitch) as Delta D_roll and W/2 sin(Roll) as
Delta D_pitch; here the terms are named by the angle that causes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DraftComponents:
    """Both terms of Eq. 11, m; floats for scalar input, arrays when broadcast.

    from_pitch: L/2 |sin pitch|, m (the paper's Delta D_roll).
    from_roll: W/2 |sin roll|, m (the paper's Delta D_pitch).
    """

    from_pitch: float | np.ndarray
    from_roll: float | np.ndarray


def draft_components(length, width, roll, pitch) -> DraftComponents:
    """Both draft-change terms of Eq. 11; inputs broadcast.

    length: hull length L_usv, m, > 0.
    width: hull width W_usv, m, > 0.
    roll: roll angle about body x, rad.
    pitch: pitch angle about body y, rad.
    returns: DraftComponents(from_pitch = L/2 |sin pitch|, from_roll = W/2 |sin roll|), m.
    """
    length, width = _positive("length", length), _positive("width", width)
    from_pitch = 0.5 * length * np.abs(np.sin(pitch))
    from_roll = 0.5 * width * np.abs(np.sin(roll))
    return DraftComponents(_scalar_or_array(from_pitch), _scalar_or_array(from_roll))


def draft_change(length, width, roll, pitch) -> float | np.ndarray:
    """Draft change D_change = max(L/2 |sin pitch|, W/2 |sin roll|) (Eq. 11, Alg. 1 line 13).

    length: hull length L_usv, m, > 0.
    width: hull width W_usv, m, > 0.
    roll: roll angle about body x, rad; the sign does not matter.
    pitch: pitch angle about body y, rad; the sign does not matter.
    returns: extra depth of the hull's lowest point, m; float for scalars, else broadcast
        array; NaN angles give NaN.
    """
    terms = draft_components(length, width, roll, pitch)
    return _scalar_or_array(np.maximum(terms.from_pitch, terms.from_roll))


def _positive(name: str, value) -> np.ndarray:
    """value as a float array after checking every element is finite and > 0."""
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array) & (array > 0)):
        raise ValueError(f"{name} must be > 0 m and finite, got {value}")
    return array


def _scalar_or_array(x: np.ndarray) -> float | np.ndarray:
    """A Python float for a 0-d result, else the array."""
    return float(x) if np.ndim(x) == 0 else x
