"""Safety levels of Algorithm 1, lines 14-21."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from simbench.algorithms.risk import NO_MEASUREMENT, SafetyLevel, assess, clearance

# Exactly representable, so clearance hits each boundary without rounding.
HEAVE, CHANGE, DRAFT, S_C = 0.125, 0.0625, 0.25, 2.0


def test_levels_are_ordered_worst_first():
    assert min(SafetyLevel) is SafetyLevel.DEADZONE
    assert SafetyLevel.DEADZONE < SafetyLevel.SEMISAFE < SafetyLevel.SAFE


def test_clearance_subtracts_heave_and_draft_change():
    assert clearance(0.5, HEAVE, CHANGE) == 0.3125
    np.testing.assert_array_equal(clearance([0.5, np.nan], HEAVE, CHANGE), [0.3125, np.nan])


BOUNDARY_DEPTH = DRAFT + HEAVE + CHANGE  # 0.4375 m: clearance == draft
SAFE_DEPTH = S_C * DRAFT + HEAVE + CHANGE  # 0.6875 m: clearance == S_c * draft


def test_boundaries_are_hit_exactly():
    assert clearance(BOUNDARY_DEPTH, HEAVE, CHANGE) == DRAFT
    assert clearance(SAFE_DEPTH, HEAVE, CHANGE) == S_C * DRAFT


@pytest.mark.parametrize(
    ("depth", "level"),
    [
        (BOUNDARY_DEPTH, SafetyLevel.DEADZONE),  # clearance == draft collides
        (np.nextafter(BOUNDARY_DEPTH, 1.0), SafetyLevel.SEMISAFE),
        (np.nextafter(SAFE_DEPTH, 0.0), SafetyLevel.SEMISAFE),
        (SAFE_DEPTH, SafetyLevel.SAFE),  # clearance == S_c * draft is safe
        (0.0, SafetyLevel.DEADZONE),
        (np.inf, SafetyLevel.SAFE),
    ],
)
def test_boundaries(depth, level):
    assert assess(depth, HEAVE, CHANGE, DRAFT, S_C) is level


def test_unit_safety_coefficient_has_no_semisafe_band():
    assert assess(DRAFT, 0.0, 0.0, DRAFT, 1.0) is SafetyLevel.DEADZONE
    assert assess(np.nextafter(DRAFT, 1.0), 0.0, 0.0, DRAFT, 1.0) is SafetyLevel.SAFE


def test_paper_obj1_case_study():
    # Section V-D: R_h = 1.38 cm, D_change = 3.57 cm, D_draft = 6.5 cm, S_c = 2.
    args = {"heave_range": 0.0138, "draft_change": 0.0357, "draft": 0.065, "safety_coefficient": 2}
    # The paper prints 4.23 - 1.38 - 3.57 = 0.72 cm; it is -0.72 cm, DEADZONE either way.
    assert clearance(0.0423, 0.0138, 0.0357) == pytest.approx(-0.0072)
    assert assess(0.0423, **args) is SafetyLevel.DEADZONE  # raw depth: yellow scan obstacle
    assert clearance(0.203, 0.0138, 0.0357) == pytest.approx(0.1535)
    assert assess(0.203, **args) is SafetyLevel.SAFE  # rectified depth: green scan ignores it


def test_arrays_give_int8_and_mark_missing_depth():
    levels = assess([0.0, 0.6, 0.9, np.nan], HEAVE, CHANGE, DRAFT, S_C)
    assert levels.dtype == np.int8
    np.testing.assert_array_equal(levels, [0, 1, 2, NO_MEASUREMENT])


def test_scalar_nan_depth_raises():
    with pytest.raises(ValueError, match="^depth must"):
        assess(np.nan, HEAVE, CHANGE, DRAFT, S_C)


depths = hnp.arrays(np.float64, st.integers(1, 30), elements=st.floats(-0.5, 1.5))


# heave_range, draft_change, draft, safety_coefficient
parameters = st.tuples(
    st.floats(0.0, 0.2), st.floats(0.0, 0.1), st.floats(0.01, 0.3), st.floats(1.0, 4.0)
)


@settings(max_examples=100, deadline=None)
@given(depth=depths, rest=parameters)
def test_vectorized_matches_scalar_calls(depth, rest):
    levels = assess(depth, *rest)
    assert levels.shape == depth.shape
    np.testing.assert_array_equal(levels, [assess(float(d), *rest) for d in depth])


def test_all_inputs_broadcast():
    levels = assess(np.array([[0.2], [0.6]]), HEAVE, CHANGE, np.array([0.05, 0.25, 0.5]), S_C)
    assert levels.shape == (2, 3)
    drafts = (0.05, 0.25, 0.5)
    expected = [[assess(d, HEAVE, CHANGE, dr, S_C) for dr in drafts] for d in (0.2, 0.6)]
    np.testing.assert_array_equal(levels, expected)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"draft": 0.0}, "draft must be finite and > 0 m"),
        ({"draft": -0.065}, "draft must be finite and > 0 m"),
        ({"safety_coefficient": 0.5}, "safety_coefficient must be finite and >= 1"),
        ({"heave_range": -0.01}, "heave_range must be finite and >= 0 m"),
        ({"heave_range": np.nan}, "heave_range must be finite and >= 0 m"),
        ({"draft_change": [0.01, -0.01]}, "draft_change must be finite and >= 0 m"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = {"depth": 0.2, "heave_range": 0.0138, "draft_change": 0.0357}
    args |= {"draft": 0.065, "safety_coefficient": 2.0}
    with pytest.raises(ValueError, match=f"^{message}, got"):
        assess(**(args | kwargs))
