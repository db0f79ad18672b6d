"""A scene updated in place renders the frame a fresh load renders, bit for bit; anything
but the sea's heights and the pose loads a fresh scene."""

import numpy as np

from simbench.algorithms.camera import StereoRig, look_rotation
from simbench.bench.chain.frames import jonswap_sea, render_frame
from simbench.render import SceneCache
from simbench.scenes.layout import harbor_layout


def _rig(k, res=(212, 120)):
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=res)
    pose = look_rotation(np.radians(25 + 2 * k), 0.05 * k, 0.02 * k)
    return rig.left.moved(center=[0.1 * k, -0.05 * k, 0.085 + 0.01 * k], rotation=pose), rig.baseline


def test_frames_from_the_updated_scene_are_the_fresh_frames(mi):
    layout, wave = harbor_layout(0), jonswap_sea(0.02, 1.5, 0)
    cache = SceneCache()
    for k in range(3):
        rig = StereoRig(*_rig(k))
        kept = render_frame(layout, rig, wave, 0.4 + 0.1 * k, 2, seed=k, scenes=cache)
        fresh = render_frame(layout, rig, wave, 0.4 + 0.1 * k, 2, seed=k)
        np.testing.assert_array_equal(kept.left, fresh.left)
        np.testing.assert_array_equal(kept.right, fresh.right)
        for name in ("valid", "object_ids", "apparent_depth", "true_points"):
            np.testing.assert_array_equal(getattr(kept.truth, name), getattr(fresh.truth, name))
    assert (cache.loads, cache.updates) == (1, 2)
    # the frames did change: the cache is not handing back a stale picture
    assert not np.array_equal(kept.left, render_frame(layout, StereoRig(*_rig(0)), wave, 0.4, 2,
                                                      seed=0).left)


def test_new_sensors_reuse_the_scene_and_new_geometry_loads_one(mi):
    """Another sample count, or a pose within the water grading's quantum: the kept scene
    with that frame's sensors (the fresh frame's bytes); another image size (whose water is
    graded otherwise at 212 px), other obstacles, or calm water's coarser mesh: a fresh load."""
    layout, wave = harbor_layout(0), jonswap_sea(0.02, 1.5, 0)
    cache = SceneCache()
    rig = StereoRig(*_rig(0))
    render_frame(layout, rig, wave, 0.4, 2, seed=0, scenes=cache)
    for other, spp in ((rig, 4), (StereoRig(*_rig(1)), 2)):
        kept = render_frame(layout, other, wave, 0.5, spp, seed=3, scenes=cache)
        fresh = render_frame(layout, other, wave, 0.5, spp, seed=3)
        np.testing.assert_array_equal(kept.left, fresh.left)
        np.testing.assert_array_equal(kept.right, fresh.right)
    assert (cache.loads, cache.updates) == (1, 2)
    render_frame(layout, StereoRig(*_rig(1, res=(106, 60))), wave, 0.4, 2, seed=0, scenes=cache)
    render_frame(harbor_layout(1), rig, wave, 0.4, 2, seed=0, scenes=cache)
    render_frame(harbor_layout(1), rig, None, 0.4, 2, seed=0, scenes=cache)
    assert (cache.loads, cache.updates) == (4, 2)
