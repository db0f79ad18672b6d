"""Rendering through flat and wavy water: camera agreement, truth, integrators, SGBM."""

import numpy as np
import pytest

from simbench.algorithms.camera import StereoRig
from simbench.algorithms.refraction import apparent_point
from simbench.algorithms.stereo import depth_from_disparity, match
from simbench.render import FrozenSurface, Sky, render_stereo, scene_parts
from simbench.render.mitsuba_scene import SceneParts, build_scene
from simbench.render.stereo_render import integrator_dict, render_linear
from simbench.render.truth import pixel_truth
from simbench.scenes.layout import Layout, Obstacle, benchmark_layout, fig11_layout
from simbench.wave import Spectrum, WaveField

LUMA = np.array([0.2126, 0.7152, 0.0722])


def test_mitsuba_camera_matches_our_pinhole(mi, small_rig):
    """A white dry box on a black seabed: the rendered box and the truth mask coincide."""
    box = Obstacle(1, "box", (0.3, 0.05, 0.02), (0.1, 0.1, 0.03), 0.0, 1.0, 3)
    lay = Layout("cam", 0.4, (box,), seabed_albedo=0.02)
    parts = scene_parts(lay, texture_px=128)
    flat = np.full((8, 8), 0.5)  # untextured: reflectance = albedo
    black = Sky(sun_elevation_deg=30.0, sun_azimuth_deg=180.0, zenith=(0, 0, 0), horizon=(0, 0, 0),
                ground=(0, 0, 0))  # only the sun, behind the camera: no sky in the water
    parts = SceneParts(tuple((i, m, flat, a) for i, m, _, a in parts.obstacles),
                       (parts.seabed[0], flat, 0.02), parts.water, black)
    built = build_scene(mi, parts, small_rig, integrator_dict(parts), 16, 0)
    img = render_linear(mi, built, 0, 16, 0) @ LUMA
    truth = pixel_truth(mi, built, small_rig, parts.optics.ior)
    mask = truth.object_ids == 1
    assert mask.sum() > 200
    rows, cols = np.maximum(np.argwhere(mask).min(0) - 4, 0), np.argwhere(mask).max(0) + 5
    win = (slice(rows[0], cols[0]), slice(rows[1], cols[1]))  # the box and a margin of seabed
    bright = img[win] > 0.3 * np.median(img[win][mask[win]])
    assert (bright == mask[win]).mean() > 0.97
    for axis in (0, 1):
        c_truth = np.argwhere(mask[win])[:, axis].mean()
        c_img = np.argwhere(bright)[:, axis].mean()
        assert c_img == pytest.approx(c_truth, abs=0.3)


def test_flat_water_truth_is_geometry(mi, small_rig):
    depths = [0.11, 0.21]
    lay = benchmark_layout(depths, [0.5, 0.7], [0.1, -0.15], seabed_depth=0.4)
    parts = scene_parts(lay, texture_px=128)
    built = build_scene(mi, parts, small_rig, integrator_dict(parts), 1, 0)
    t = pixel_truth(mi, built, small_rig, parts.optics.ior)
    seabed = (t.object_ids == 0) & t.underwater
    assert seabed.mean() > 0.5
    np.testing.assert_allclose(t.true_points[seabed][:, 2], -0.4, atol=2e-5)
    for k, d in enumerate(depths, start=1):
        top = (t.object_ids == k) & (np.abs(t.true_points[..., 2] + d) < 1e-3)
        assert top.sum() > 10
    # apparent depth is the forward model applied to the true points, shallower than truth
    v = t.valid & t.underwater
    app, _ = apparent_point(t.true_points[v], small_rig, parts.optics.ior)
    z = small_rig.left.to_camera(app)[:, 2]
    np.testing.assert_allclose(t.apparent_depth[v], z, rtol=1e-12)
    assert np.all(t.apparent_depth[v] < t.true_depth[v])
    assert t.valid.mean() > 0.8


def test_wavy_water_truth_masks_ambiguous_pixels(mi, small_rig):
    wave = WaveField.from_spectrum(Spectrum.jonswap(0.03, 1.5), 32, seed=4)
    parts = scene_parts(fig11_layout(0), wave, 0.7, texture_px=128)
    built = build_scene(mi, parts, small_rig, integrator_dict(parts), 1, 0)
    t = pixel_truth(mi, built, small_rig, parts.optics.ior, FrozenSurface(wave, 0.7))
    v = t.valid & t.underwater
    assert 0.3 < t.valid.mean() < 1.0
    # valid pixels: the Fermat path leads back to the pixel (checked inside) and depths are sane
    assert np.all(t.apparent_depth[v] > 0) and np.all(np.isfinite(t.true_depth[v]))
    assert np.nanmax(np.abs(t.vertical_disparity)) > 1.0


def test_split_integrator_agrees_with_path_reference(mi, small_rig):
    """Mean linear luminance per region, split (16 spp) against Mitsuba volpath (256 spp).

    Tolerance: within 15 % on the seabed and box tops seen through the water, 40 % on every
    other region with enough pixels. The split integrator lacks caustics, interreflections
    and ambient occlusion: vertical faces next to the seabed (box sides, pillar bases) come
    out brighter than the reference, shadowed seabed corners darker.
    """
    lay = benchmark_layout([0.11, 0.2], [0.5, 0.7], [0.15, -0.1], seabed_depth=0.4)
    parts = scene_parts(lay, texture_px=128)
    images, built = {}, None
    for kind, spp in (("fresnel_split", 16), ("path", 256)):
        built = build_scene(mi, parts, small_rig, integrator_dict(parts, kind), spp, 0)
        images[kind] = render_linear(mi, built, 0, spp, 0) @ LUMA
    t = pixel_truth(mi, built, small_rig, parts.optics.ior)
    tops = t.underwater & (t.object_ids > 0) & (np.abs(t.true_points[..., 2] + np.where(
        t.object_ids == 1, 0.11, 0.2)) < 1e-3)
    regions = {"seabed": (t.object_ids == 0) & t.underwater, "tops": tops,
               "sides": (t.object_ids > 0) & ~tops}
    for name, m in regions.items():
        ratio = images["fresnel_split"][m].mean() / images["path"][m].mean()
        tol = 0.15 if name in ("seabed", "tops") else 0.40
        assert m.sum() > 30 and abs(ratio - 1) < tol, (name, ratio)


def test_sgbm_on_a_render_measures_the_apparent_depth(mi):
    rig = StereoRig.d435i(0.085, np.radians(30), resolution=(424, 240))
    lay = benchmark_layout([0.14, 0.2], [0.5, 0.65], [0.12, -0.12], seabed_depth=0.4)
    frame = render_stereo(scene_parts(lay, texture_px=512), rig, spp=4)
    disp = match(frame.left, frame.right)
    z = depth_from_disparity(disp, rig.baseline, rig.left.fx)
    t = frame.truth
    box = np.isfinite(z) & t.valid & (t.object_ids > 0)
    assert box.sum() > 100
    err = z[box] - t.apparent_depth[box]
    assert abs(np.median(err)) < 0.003
    assert np.median(z[box] - t.true_depth[box]) < -0.02  # stereo sees the boxes too shallow


def test_same_seed_same_images(mi, small_rig):
    parts = scene_parts(fig11_layout(0), texture_px=128)
    a = render_stereo(parts, small_rig, spp=2, seed=5)
    b = render_stereo(parts, small_rig, spp=2, seed=5)
    assert np.array_equal(a.left, b.left) and np.array_equal(a.right, b.right)
    assert np.array_equal(a.truth.valid, b.truth.valid)
    assert a.variant in ("llvm_ad_rgb", "cuda_ad_rgb", "scalar_rgb")
