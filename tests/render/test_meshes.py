"""Meshes: closed obstacles of exact extent, seabed and water grids, analytic water normals."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.render.meshes import (WAVELENGTH_SAMPLES, MeshArrays, obstacle_mesh, seabed_mesh,
                                    water_mesh, water_spacing)
from simbench.render.textures import DEFAULT_TEXTURE_SCALE_M, TEXTURE_PX
from simbench.scenes.layout import Obstacle, fig11_layout, pool_layout
from simbench.wave import Spectrum, WaveField

TILE_M = DEFAULT_TEXTURE_SCALE_M * TEXTURE_PX
OBSTACLES = fig11_layout().obstacles + pool_layout(5).obstacles
EXTENT = (-0.2, 1.0, -0.5, 0.4)


@pytest.fixture(scope="module")
def field():
    return WaveField.from_spectrum(Spectrum.jonswap(0.043, 1.8), 24, seed=11)


def _local(mesh: MeshArrays, ob: Obstacle) -> np.ndarray:
    """Vertices in the obstacle's frame (m): centre removed, yaw undone."""
    c, s = math.cos(ob.yaw), math.sin(ob.yaw)
    d = mesh.vertices - np.asarray(ob.center)
    return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]])


@pytest.mark.parametrize("ob", OBSTACLES, ids=lambda o: f"{o.kind}{o.obj_id}")
def test_obstacle_mesh_closed_outward_and_deterministic(ob):
    mesh = obstacle_mesh(ob)
    tm = mesh.to_trimesh()
    tm.merge_vertices(merge_tex=True, merge_norm=True)
    assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    fn = mesh.face_normals()
    assert np.all(np.sum(mesh.normals[mesh.faces[:, 0]] * fn, axis=1) > 0)  # shading ~ geometry
    assert mesh.vertices[:, 2].max() == pytest.approx(ob.top_z, abs=1e-12)
    assert mesh.vertices[:, 2].min() == pytest.approx(ob.bottom_z, abs=1e-12)
    assert np.hypot(*_local(mesh, ob)[:, :2].T).max() <= ob.footprint_radius + 1e-12
    again = obstacle_mesh(ob)
    assert all(np.array_equal(getattr(mesh, a), getattr(again, a))
               for a in ("vertices", "faces", "normals", "uv"))
    assert mesh.faces.dtype == np.int32 and mesh.vertices.dtype == np.float64


def test_box_vertices_span_exactly_the_box():
    ob = Obstacle(1, "box", (0.7, 0.1, -0.305), (0.1, 0.08, 0.19))
    v = obstacle_mesh(ob).vertices
    assert np.array_equal(v.min(axis=0), np.asarray(ob.center) - np.asarray(ob.size) / 2)
    assert np.array_equal(v.max(axis=0), np.asarray(ob.center) + np.asarray(ob.size) / 2)
    turned = Obstacle(1, "box", (0.7, 0.1, -0.305), (0.1, 0.08, 0.19), yaw=0.7)
    local = _local(obstacle_mesh(turned), turned)
    assert np.allclose(np.abs(local), np.asarray(turned.size) / 2, atol=1e-12)


def test_box_uv_density_is_uniform_in_metres():
    ob = Obstacle(1, "box", (0.5, 0.0, -0.2), (0.1, 0.05, 0.3), yaw=0.3)
    mesh = obstacle_mesh(ob, texture_scale=0.002, texture_px=512)
    e = mesh.faces[:, [0, 1]]
    metres = np.linalg.norm(np.diff(mesh.vertices[e], axis=1)[:, 0], axis=1)
    tiles = np.linalg.norm(np.diff(mesh.uv[e], axis=1)[:, 0], axis=1)
    assert np.allclose(tiles, metres / (0.002 * 512))


@settings(max_examples=25, deadline=None)
@given(radius=st.floats(0.005, 0.5), height=st.floats(0.05, 2.0))
def test_cylinder_faceting_error_below_half_a_millimetre(radius, height):
    ob = Obstacle(2, "pillar", (1.0, 0.2, 0.0), (radius, radius, height))
    mesh = obstacle_mesh(ob)
    local = _local(mesh, ob)
    r = np.hypot(local[:, 0], local[:, 1])
    rim = r > radius / 2
    assert np.allclose(r[rim], radius, rtol=1e-12)
    side = mesh.faces[np.abs(mesh.face_normals()[:, 2]) < 0.5]
    mid = (local[side[:, 0]] + local[side[:, 1]]) / 2  # each side triangle has one ring edge
    mids = np.vstack([mid, (local[side[:, 1]] + local[side[:, 2]]) / 2,
                      (local[side[:, 0]] + local[side[:, 2]]) / 2])
    assert radius - np.hypot(mids[:, 0], mids[:, 1]).min() < 0.5e-3
    assert np.ptp(local[:, 2]) == pytest.approx(height)


def test_rock_is_a_bumped_ellipsoid_of_a_few_percent():
    ob = Obstacle(4, "rock", (1.0, 0.0, -0.3), (0.09, 0.07, 0.05), yaw=0.5, texture_seed=9)
    local = _local(obstacle_mesh(ob), ob)
    ellipsoid_radius = np.linalg.norm(local / np.asarray(ob.size), axis=1)
    assert 0.9 < ellipsoid_radius.min() and ellipsoid_radius.max() < 1.06
    assert ellipsoid_radius.std() > 1e-3  # displaced, not a plain ellipsoid
    other = Obstacle(4, "rock", (1.0, 0.0, -0.3), (0.09, 0.07, 0.05), yaw=0.5, texture_seed=10)
    assert not np.array_equal(obstacle_mesh(other).vertices, obstacle_mesh(ob).vertices)


def test_seabed_flat_up_with_metric_uv():
    layout = fig11_layout()
    mesh = seabed_mesh(layout, spacing=0.1)
    assert np.all(mesh.vertices[:, 2] == -layout.seabed_depth)
    assert np.allclose(mesh.vertices[:, :2].min(0), [layout.extent[0], layout.extent[2]])
    assert np.allclose(mesh.vertices[:, :2].max(0), [layout.extent[1], layout.extent[3]])
    assert np.all(mesh.face_normals()[:, 2] > 0.999)
    assert np.allclose(mesh.uv, mesh.vertices[:, :2] / TILE_M)


def test_water_mesh_matches_the_field_analytically(field):
    t = 1.37
    mesh = water_mesh(field, t, EXTENT, 0.02)
    x, y, z = mesh.vertices.T
    assert np.allclose(z, field.elevation(x, y, t), atol=1e-12)
    sx, sy = field.slope(x, y, t)
    analytic = np.column_stack([-sx, -sy, np.ones_like(sx)])
    analytic /= np.linalg.norm(analytic, axis=1, keepdims=True)
    assert np.allclose(mesh.normals, analytic, atol=1e-12)
    assert np.all(mesh.normals[:, 2] > 0)
    assert np.all(mesh.face_normals()[:, 2] > 0)  # CCW from above
    tm = mesh.to_trimesh()
    assert tm.is_winding_consistent


def test_water_grid_spacing_and_flat_case():
    mesh = water_mesh(None, 0.0, EXTENT, 0.03)
    xs, ys = np.unique(mesh.vertices[:, 0]), np.unique(mesh.vertices[:, 1])
    assert np.diff(xs).max() <= 0.03 + 1e-12 and np.diff(ys).max() <= 0.03 + 1e-12
    assert (xs[0], xs[-1], ys[0], ys[-1]) == pytest.approx(EXTENT)
    assert np.all(mesh.vertices[:, 2] == 0) and np.all(mesh.normals == [0, 0, 1])
    assert np.all(mesh.face_normals()[:, 2] > 0.999)
    assert np.array_equal(mesh.vertices, water_mesh(None, 0.0, EXTENT, 0.03).vertices)


def test_water_spacing_rule_and_cap(field):
    chosen = water_spacing(field, EXTENT)
    assert not chosen.capped
    assert chosen.spacing <= field.shortest_wavelength / WAVELENGTH_SAMPLES
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        water_spacing(field, EXTENT)
    with pytest.warns(RuntimeWarning, match="capped"):
        capped = water_spacing(field, EXTENT, max_vertices=500)
    assert capped.capped and capped.spacing > capped.rule_spacing
    assert len(water_mesh(None, 0.0, EXTENT, capped.spacing).vertices) <= 500
    assert water_spacing(None, EXTENT, max_spacing=0.05).spacing == 0.05


def test_mesh_arrays_validate_shapes():
    with pytest.raises(ValueError, match="vertices"):
        MeshArrays(np.zeros((3, 2)), np.zeros((1, 3)), np.zeros((3, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="faces"):
        MeshArrays(np.zeros((3, 3)), [[0, 1, 5]], np.zeros((3, 3)), np.zeros((3, 2)))
