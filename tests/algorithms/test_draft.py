"""Rotation-induced draft change (Eq. 11)."""

import numpy as np
import pytest

from simbench.algorithms.draft import draft_change, draft_components

L_USV, W_USV = 0.82, 0.52  # USV-G, Table I
FIVE_DEG = np.deg2rad(5.0)


def test_paper_values_at_five_degrees():
    # Section V-C: +-5 deg gives 3.57 cm from pitch and 2.27 cm from roll.
    terms = draft_components(L_USV, W_USV, roll=FIVE_DEG, pitch=FIVE_DEG)
    assert round(terms.from_pitch * 100, 2) == 3.57
    assert round(terms.from_roll * 100, 2) == 2.27
    assert draft_change(L_USV, W_USV, FIVE_DEG, FIVE_DEG) == terms.from_pitch


@pytest.mark.parametrize("roll_sign", [1, -1])
@pytest.mark.parametrize("pitch_sign", [1, -1])
def test_symmetric_in_sign(roll_sign, pitch_sign):
    signed = draft_change(L_USV, W_USV, roll_sign * FIVE_DEG, pitch_sign * FIVE_DEG)
    assert signed == draft_change(L_USV, W_USV, FIVE_DEG, FIVE_DEG)


def test_larger_term_wins():
    assert draft_change(L_USV, W_USV, roll=0.1, pitch=0.0) == pytest.approx(0.26 * np.sin(0.1))
    assert draft_change(L_USV, W_USV, roll=0.0, pitch=0.1) == pytest.approx(0.41 * np.sin(0.1))
    assert draft_change(L_USV, W_USV, 0.0, 0.0) == 0.0


def test_scalars_give_float_and_arrays_broadcast():
    assert isinstance(draft_change(L_USV, W_USV, 0.05, 0.02), float)
    roll = np.linspace(-0.2, 0.2, 5)[:, None]
    pitch = np.linspace(-0.1, 0.1, 3)[None, :]
    out = draft_change(L_USV, W_USV, roll, pitch)
    assert out.shape == (5, 3)
    expected = [[draft_change(L_USV, W_USV, r, p) for p in pitch[0]] for r in roll[:, 0]]
    np.testing.assert_allclose(out, expected, rtol=0, atol=0)


@pytest.mark.parametrize(
    ("length", "width", "name"),
    [
        (0.0, W_USV, "length"),
        (-0.82, W_USV, "length"),
        (np.nan, W_USV, "length"),
        (L_USV, 0.0, "width"),
        (L_USV, -1.0, "width"),
        (L_USV, [0.5, 0.0], "width"),
    ],
)
def test_non_positive_size_raises(length, width, name):
    with pytest.raises(ValueError, match=f"^{name} must be > 0 m"):
        draft_change(length, width, FIVE_DEG, FIVE_DEG)
