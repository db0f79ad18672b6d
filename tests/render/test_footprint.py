"""The water mesh covers what the cameras see: every pixel ray that meets the sea lands in
the footprint, the cropped mesh keeps every cell near it, and a frame rendered with the
cropped mesh is the frame rendered with the whole one."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.algorithms.camera import StereoRig, look_rotation
from simbench.render import footprint as F
from simbench.render.meshes import KEEP_BLOCK, water_mesh
from simbench.scenes.layout import harbor_layout


def _rig(h, pitch, yaw, roll, res=(106, 60)):
    rig = StereoRig.d435i(h, pitch, resolution=res)
    return StereoRig(rig.left.moved(rotation=look_rotation(pitch, yaw, roll)), rig.baseline)


@settings(max_examples=40, deadline=None)
@given(h=st.floats(0.03, 1.0), pitch=st.floats(-0.2, 1.5), yaw=st.floats(-3.1, 3.1),
       roll=st.floats(-0.4, 0.4), z_low=st.floats(-0.1, 0.0))
def test_every_pixel_ray_that_meets_the_sea_lands_in_the_footprint(h, pitch, yaw, roll, z_low):
    rig = _rig(h, pitch, yaw, roll)
    far = 20.0
    eq = F.footprint((rig.left, rig.right), z_low, far)
    if eq is None:  # nothing of the sea in view: no ray may land
        assert all(not (cam.ray_directions(np.array([0.0, cam.width - 1.0]),
                                           np.array([cam.height - 1.0] * 2))[:, 2] < 0).any()
                   for cam in (rig.left, rig.right))
        return
    for cam in (rig.left, rig.right):
        u, v = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
        d = cam.ray_directions(u, v).reshape(-1, 3)
        for z in (z_low, 0.5 * z_low, 0.0):  # anywhere between the trough and the mean level
            down = d[:, 2] < 0
            s = (z - cam.center[2]) / d[down, 2]
            p = cam.center + s[:, None] * d[down]
            near = np.hypot(p[:, 0] - cam.center[0], p[:, 1] - cam.center[1]) < far
            assert F.inside(eq, p[near, 0], p[near, 1], 1e-9).all()


def test_the_footprint_is_not_everything():
    """Looking steeply down from 8.5 cm, the footprint is a small patch: far points, and
    points behind the camera, are outside."""
    rig = _rig(0.085, np.radians(70), 0.0, 0.0)
    eq = F.footprint((rig.left, rig.right), -0.02, 20.0)
    assert F.inside(eq, np.array([0.03]), np.array([0.0]), 0.0).all()
    assert not F.inside(eq, np.array([2.0, -1.0, 0.0]), np.array([0.0, 0.0, 2.0]), 0.0).any()


def test_the_cropped_mesh_keeps_every_cell_near_the_footprint():
    from simbench.bench.chain.frames import jonswap_sea

    layout, wave = harbor_layout(0), jonswap_sea(0.02, 1.5, 0)
    rig = _rig(0.085, np.radians(60), 0.4, 0.0)
    keep = F.visible_water(rig, layout, wave)
    spacing = 0.05
    whole = water_mesh(wave, 1.0, layout.extent, spacing)
    crop = water_mesh(wave, 1.0, layout.extent, spacing, keep=keep)
    assert len(crop.faces) < 0.75 * len(whole.faces)
    assert crop.faces.min() == 0 and crop.faces.max() == len(crop.vertices) - 1
    # the cropped mesh's vertices are the whole one's, at the same places with the same normals
    key = {tuple(np.round(v, 9)) for v in whole.vertices}
    assert all(tuple(np.round(v, 9)) in key for v in crop.vertices[::97])
    # every cell whose centre is within reach of the footprint is there
    centres = crop.vertices[crop.faces].mean(axis=1)[:, :2]
    wc = whole.vertices[whole.faces].mean(axis=1)[:, :2]
    wanted = wc[keep(wc[:, 0], wc[:, 1], 0.0)]
    have = {tuple(np.round(c, 6)) for c in centres}
    assert all(tuple(np.round(c, 6)) in have for c in wanted)
    assert KEEP_BLOCK >= 1


def test_a_frame_with_the_cropped_water_is_the_frame_with_the_whole(mi):
    from simbench.bench.chain.frames import jonswap_sea
    from simbench.render import scene_parts
    from simbench.render.parts import TRUTH_GRID_M, truth_surface
    from simbench.render.stereo_render import render_stereo

    layout, wave = harbor_layout(0), jonswap_sea(0.02, 1.5, 0)
    rig = _rig(0.085, np.radians(55), 0.0, 0.0, res=(212, 120))
    surface = truth_surface(wave, 0.5, layout.extent, TRUTH_GRID_M)
    whole = scene_parts(layout, wave, 0.5, texture_px=128)
    crop = scene_parts(layout, wave, 0.5, texture_px=128, view=rig)
    assert len(crop.water.faces) < 0.75 * len(whole.water.faces)
    a = render_stereo(whole, rig, 2, seed=0, surface=surface)
    b = render_stereo(crop, rig, 2, seed=0, surface=surface)
    for x, y in ((a.left, b.left), (a.right, b.right)):
        assert (x != y).mean() < 1e-3 and np.abs(x.astype(int) - y).max() <= 16
    np.testing.assert_array_equal(a.truth.valid, b.truth.valid)
    ok = a.truth.valid
    np.testing.assert_allclose(a.truth.apparent_depth[ok], b.truth.apparent_depth[ok], atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(lo=st.floats(-5, 0), span=st.floats(0.5, 12), spacing=st.floats(0.005, 0.05),
       centre=st.floats(-6, 12), fx=st.floats(20, 900), slack=st.floats(0, 0.5))
def test_graded_nodes_are_uniform_nodes_never_coarser_than_a_pixel(lo, span, spacing, centre,
                                                                    fx, slack):
    from simbench.render.meshes import _grid, graded_nodes

    nodes = _grid((lo, lo + span, 0.0, 1.0), spacing)[0]
    kept = graded_nodes(nodes, spacing, centre, 1.0 / fx, slack)
    assert np.isin(kept, nodes).all() and kept[0] == nodes[0] and kept[-1] == nodes[-1]
    assert np.all(np.diff(kept) > 0)
    gap = np.diff(kept)
    near = np.minimum(np.abs(kept[:-1] - centre), np.abs(kept[1:] - centre))
    inside = (kept[:-1] <= centre) & (centre <= kept[1:])  # the gap around the centre
    allowed = np.maximum(spacing, (np.where(inside, 0.0, near) - slack) / fx)
    assert np.all(gap <= allowed + 1e-9)
    step = np.diff(nodes).max()
    if 2 * step > (np.abs(nodes - centre).max() - slack) / fx:  # nothing may thin out
        np.testing.assert_array_equal(kept, nodes)


def test_the_graded_water_changes_nothing_at_full_size_and_little_at_212(mi):
    """At 848x480 (and 424x240) the harbor water is the uniform mesh, vertex for vertex; at
    212x120 a quarter of it goes, and the frame hardly changes: the same valid pixels and
    apparent depths, a few pixels a few grey levels off."""
    from simbench.bench.chain.frames import jonswap_sea
    from simbench.render import scene_parts
    from simbench.render.parts import TRUTH_GRID_M, truth_surface
    from simbench.render.stereo_render import render_stereo

    layout, wave = harbor_layout(0), jonswap_sea(0.02, 1.5, 0)
    uniform = scene_parts(layout, wave, 1.0, texture_px=128)
    for res in ((848, 480), (424, 240)):
        rig = StereoRig.d435i(0.085, np.radians(25), resolution=res)
        graded = scene_parts(layout, wave, 1.0, texture_px=128, view=rig)
        np.testing.assert_array_equal(graded.water.vertices, uniform.water.vertices)
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=(212, 120))
    graded = scene_parts(layout, wave, 1.0, texture_px=128, view=rig)
    assert len(graded.water.vertices) < 0.8 * len(uniform.water.vertices)
    surface = truth_surface(wave, 1.0, layout.extent, TRUTH_GRID_M)
    a = render_stereo(uniform, rig, 2, seed=0, surface=surface)
    b = render_stereo(graded, rig, 2, seed=0, surface=surface)
    diff = np.abs(a.left.astype(int) - b.left)
    assert diff.mean() < 0.1 and (diff > 2).mean() < 0.005
    assert (a.truth.valid ^ b.truth.valid).mean() < 0.002
    both = a.truth.valid & b.truth.valid
    assert np.quantile(np.abs(a.truth.apparent_depth - b.truth.apparent_depth)[both], 0.99) < 1e-3
