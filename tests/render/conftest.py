"""Rendering fixtures: skip (with the reason) where Mitsuba is not installed."""

import importlib.util

import numpy as np
import pytest


def need_mitsuba():
    """Skip without Mitsuba; never import it here (drjit must see DRJIT_LIBLLVM_PATH first)."""
    if importlib.util.find_spec("mitsuba") is None:
        pytest.skip("rendering needs the [render] extra")


@pytest.fixture(scope="session")
def mi():
    need_mitsuba()
    from simbench.render import split_integrator
    from simbench.render.variant import mitsuba

    m = mitsuba()
    split_integrator.register(m)
    return m


@pytest.fixture(scope="session")
def small_rig():
    from simbench.algorithms.camera import StereoRig

    return StereoRig.d435i(0.085, np.radians(30), resolution=(212, 120))
