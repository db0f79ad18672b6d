"""Obstacle layouts: validation, benchmark geometry, Fig. 11 scene, seeded random layouts."""

import math

import numpy as np
import pytest

from simbench.scenes.layout import (KINDS, Layout, Obstacle, benchmark_layout, fig11_layout,
                                    harbor_layout, overlap, pool_layout)

TABLE_II_DEPTHS_M = (0.11, 0.14, 0.17, 0.20, 0.21, 0.29, 0.38)
RANGES_M = tuple(np.linspace(0.418, 0.829, 7))  # Table II's stated horizontal ranges
BEARINGS_RAD = tuple(np.radians(np.linspace(-20.0, 20.0, 7)))


def _box(**kw):
    args = dict(obj_id=1, kind="box", center=(0.5, 0.0, -0.3), size=(0.1, 0.1, 0.2))
    return Obstacle(**{**args, **kw})


@pytest.mark.parametrize("field, kw", [
    ("obj_id", dict(obj_id=0)), ("kind", dict(kind="cone")),
    ("size", dict(size=(0.1, 0.0, 0.2))), ("albedo", dict(albedo=0.0)),
    ("albedo", dict(albedo=1.5)), ("center", dict(center=(0.0, math.nan, 0.0))),
    ("texture_seed", dict(texture_seed=-1)),
    ("size of a pillar", dict(kind="pillar", size=(0.03, 0.04, 0.3))),
])
def test_obstacle_validation_names_the_field(field, kw):
    with pytest.raises(ValueError, match=field):
        _box(**kw)


@pytest.mark.parametrize("field, kw", [
    ("obj_id", dict(obstacles=(_box(), _box(center=(1.0, 0.0, -0.3))))),
    ("above the seabed", dict(seabed_depth=0.35)),
    ("seabed_depth", dict(seabed_depth=-0.4)),
    ("seabed_albedo", dict(seabed_albedo=0.0)),
    ("extent", dict(extent=(1.0, 0.0, -1.0, 1.0))),
    ("inside extent", dict(extent=(0.6, 2.0, -1.0, 1.0))),
])
def test_layout_validation_names_the_field(field, kw):
    args = dict(name="t", seabed_depth=0.4, obstacles=(_box(),))
    with pytest.raises(ValueError, match=field):
        Layout(**{**args, **kw})


def test_unknown_obj_id_is_refused():
    with pytest.raises(ValueError, match="obj_id"):
        fig11_layout().true_level_depth(99)


def test_benchmark_tops_at_requested_depths_and_ranges():
    layout = benchmark_layout(TABLE_II_DEPTHS_M, RANGES_M, BEARINGS_RAD)
    assert [o.obj_id for o in layout.obstacles] == list(range(1, 8))
    for ob, d, r, b in zip(layout.obstacles, TABLE_II_DEPTHS_M, RANGES_M, BEARINGS_RAD):
        assert ob.kind == "box" and ob.underwater
        assert layout.true_level_depth(ob.obj_id) == pytest.approx(d, abs=1e-12)
        assert math.hypot(*ob.center[:2]) == pytest.approx(r, abs=1e-12)
        assert math.atan2(ob.center[1], ob.center[0]) == pytest.approx(b, abs=1e-12)
        assert ob.bottom_z == pytest.approx(-layout.seabed_depth, abs=1e-12)
        assert ob.size[:2] == pytest.approx((0.06, 0.06))


def test_benchmark_refuses_a_top_below_the_seabed():
    with pytest.raises(ValueError, match="depths_m"):
        benchmark_layout([0.5], [0.6], [0.0], seabed_depth=0.45)


def test_fig11_has_every_kind_pillars_cross_stone_dry():
    layout = fig11_layout()
    by_kind = {k: [o for o in layout.obstacles if o.kind == k] for k in KINDS}
    assert all(by_kind.values())
    assert len(by_kind["pillar"]) == 2 and all(p.crosses_surface for p in by_kind["pillar"])
    assert all(s.dry for s in by_kind["stone"])
    assert all(o.underwater for k in ("rock", "box") for o in by_kind[k])
    assert layout.seabed_depth == pytest.approx(0.40)
    obj1 = layout.obstacle(1)
    assert obj1.kind == "box" and layout.true_level_depth(1) == pytest.approx(0.21)
    assert obj1.center[0] == pytest.approx(0.7, abs=0.05)
    stone = by_kind["stone"][0]
    assert stone.center[1] < 0 and stone.center[0] == pytest.approx(1.1, abs=0.1)
    obs = layout.obstacles
    assert not any(overlap(a, b) for i, a in enumerate(obs) for b in obs[i + 1:])


LAYOUTS = [pool_layout, harbor_layout]


@pytest.mark.parametrize("make", LAYOUTS)
@pytest.mark.parametrize("seed", [0, 1, 7, np.random.SeedSequence(42)])
def test_random_layouts_deterministic_and_non_overlapping(make, seed):
    layout = make(seed)
    assert layout == make(seed)
    obs = layout.obstacles
    assert {o.kind for o in obs} == set(KINDS)
    assert not any(overlap(a, b) for i, a in enumerate(obs) for b in obs[i + 1:])
    for o in obs:
        assert 0.3 <= o.center[0] - o.footprint_radius and o.center[0] + o.footprint_radius <= 2.5
        assert abs(o.center[1]) + o.footprint_radius <= 1.0
        assert o.bottom_z >= -layout.seabed_depth - 1e-12


def test_random_layouts_depend_on_seed_and_scene():
    assert pool_layout(0) != pool_layout(1)
    assert pool_layout(0).seabed_depth == 0.40 and harbor_layout(0).seabed_depth == 0.80
    assert pool_layout(0).obstacles[0].center != harbor_layout(0).obstacles[0].center


def test_random_layout_kinds_behave():
    for layout in (pool_layout(3), harbor_layout(3)):
        for o in layout.obstacles:
            assert {"stone": o.dry, "pillar": o.crosses_surface,
                    "rock": o.underwater, "box": o.underwater}[o.kind]


# ------------------------------------------------------------------ the procedural family

from hypothesis import given, settings, strategies as st  # noqa: E402

from simbench.scenes.layout import (FAMILY_BEARINGS_DEG, FAMILY_GAP_M, FAMILY_PILLAR_RANGES_M,  # noqa: E402
                                    FAMILY_RANGES_M, family_kinds, family_layout, overlap)

DEAD, SAFE = 0.1145, 0.1795


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), per_level=st.integers(1, 4), pillars=st.integers(0, 2),
       debris=st.integers(0, 2))
def test_a_family_member_has_its_kinds_levels_and_spacing(seed, per_level, pillars, debris):
    lay = family_layout(DEAD, SAFE, seed, per_level, pillars=pillars, debris=debris)
    kinds = family_kinds(lay)
    assert len(lay.obstacles) == 3 * per_level + pillars + debris
    assert list(kinds.values()).count("pillar") == pillars
    assert list(kinds.values()).count("debris") == debris
    tops = [-o.top_z for o in lay.obstacles if kinds[o.obj_id] in ("box", "rock")]
    # the straddling tops: as many in each level, each within 2 cm of a threshold
    assert sum(t <= DEAD for t in tops) == sum(t >= SAFE for t in tops) == per_level
    assert all(min(abs(t - DEAD), abs(t - SAFE)) <= 0.02 + 1e-9 for t in tops)
    assert all(min(abs(t - DEAD), abs(t - SAFE)) >= 0.002 - 1e-9 for t in tops)
    for o in lay.obstacles:
        k = kinds[o.obj_id]
        r = math.hypot(*o.center[:2])
        b = math.degrees(math.atan2(o.center[1], o.center[0]))
        hi = max(FAMILY_PILLAR_RANGES_M[1], FAMILY_RANGES_M[1]) if k == "pillar" else FAMILY_RANGES_M[1]
        assert FAMILY_RANGES_M[0] - 1e-9 <= r <= hi + 1e-9
        assert FAMILY_BEARINGS_DEG[0] <= b <= FAMILY_BEARINGS_DEG[1]
        assert o.bottom_z == pytest.approx(-lay.seabed_depth)       # everything stands on the seabed
        if k == "pillar":
            assert o.crosses_surface
        elif k == "debris":
            assert -lay.seabed_depth < o.top_z <= -lay.seabed_depth + 0.06
        else:
            assert o.underwater
    obs = lay.obstacles
    assert not any(overlap(a, b, FAMILY_GAP_M - 1e-9) for i, a in enumerate(obs) for b in obs[i + 1:])


def test_a_family_member_is_its_seed():
    a, b = family_layout(DEAD, SAFE, 7, 4), family_layout(DEAD, SAFE, 7, 4)
    assert a == b and family_layout(DEAD, SAFE, 8, 4) != a
    with pytest.raises(ValueError, match="cannot place"):
        family_layout(DEAD, SAFE, 0, 9, pillars=6, debris=6, ranges_m=(0.5, 0.7))
