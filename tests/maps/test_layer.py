"""The map at any alpha (rmp.maps.layer): the stored map at its own alphas, the estimator in between."""

import math

import numpy as np
import pytest

from rmp.arch import nominal_icn
from rmp.arch.rrr3.model import PAPER
from rmp.errors import InvalidParameter
from rmp.maps.layer import MapLayers, layer_at
from rmp.reliability.estimator import p_bar_f
from rmp.report.scene import map_mesh, map_texture


def test_layer_at_a_map_alpha_is_the_stored_map_bit_for_bit(env):
    fmap, est = env
    for k, a in enumerate(fmap.alphas):
        for alpha in (float(a), float(a) + 5e-10, float(np.radians(np.degrees(a)))):  # within 1e-9 rad: the map's
            layer = layer_at(fmap, PAPER, est, alpha)
            assert layer.stored and layer.source == "map" and layer.k == k and layer.alpha == float(a)
            assert np.array_equal(layer.icn, fmap.icn[k]) and np.array_equal(layer.p_f, fmap.p_f()[k])
            assert np.array_equal(layer.in_workspace, fmap.in_workspace[k])
            assert np.array_equal(layer.triangles, fmap.inside_triangles(k))
        for name in ("failure", "conditioning"):
            v, lo, hi = layer.display_field(name)
            w, lo2, hi2 = fmap.display_field(k, name)
            assert np.array_equal(v, w) and (lo, hi) == (lo2, hi2)


def test_layer_off_the_map_alphas_is_the_estimators_at_the_lattice_nodes(env):
    fmap, est = env
    alpha = math.radians(7.3)
    layer = layer_at(fmap, PAPER, est, alpha)
    poses = np.column_stack([fmap.xy, np.full(len(fmap.xy), alpha)])
    icn = nominal_icn(PAPER, poses)
    assert layer.source == "estimator" and layer.estimator == est.name and layer.k is None and layer.alpha == alpha
    assert np.array_equal(layer.icn, icn) and np.array_equal(layer.in_workspace, icn > 0)
    assert np.array_equal(layer.p_f, p_bar_f(est, poses, icn, fmap.cicn))
    assert layer.in_workspace[layer.triangles].all() and len(layer.triangles) > 10_000
    # between 0 and 15 deg: a map of its own, not a copy of a neighbour
    assert not np.array_equal(layer.p_f, fmap.p_f()[fmap.alpha_index(0.0)])
    assert 0.0 < layer.p_f[layer.in_workspace].mean() < 0.5


def test_layer_is_continuous_in_alpha_and_steps_little_at_a_map_alpha(env):
    fmap, est = env
    for deg in (-13.0, 7.3, 22.1):
        a, b = layer_at(fmap, PAPER, est, math.radians(deg)), layer_at(fmap, PAPER, est, math.radians(deg + 1e-3))
        assert np.abs(a.icn - b.icn).max() < 1e-3  # measured 1.2e-4
        assert np.abs(a.p_f - b.p_f).max() < 0.01  # measured 3.3e-3 on the steep band along the CICN contour
    k = fmap.alpha_index(0.0)
    stored, near = layer_at(fmap, PAPER, est, 0.0), layer_at(fmap, PAPER, est, 1e-7)
    assert near.source == "estimator"
    d = np.abs(stored.p_f - near.p_f)
    assert d.mean() < 1e-3 and (d > 0.01).sum() < 50 and d.max() < 0.15  # Monte Carlo map vs estimator
    assert np.abs(stored.icn - near.icn).max() < 1e-5 and stored.k == k


def test_layers_cache_per_alpha_to_1e_9_and_keep_the_latest(env):
    fmap, est = env
    layers = MapLayers(fmap, PAPER, est, size=2)
    a = layers.at(math.radians(5.0))
    assert layers.at(math.radians(5.0) + 1e-11) is a
    b = layers.at(math.radians(5.0) + 1e-6)
    assert b is not a and b.alpha != a.alpha
    layers.at(math.radians(6.0))  # a third: the least recently used (5 deg) goes
    assert layers.at(math.radians(5.0) + 1e-6) is b and layers.at(math.radians(5.0)) is not a
    assert MapLayers.key(-1e-12) == 0.0 and math.copysign(1.0, MapLayers.key(-1e-12)) == 1.0


def test_layer_outside_the_map_range_is_refused_in_one_line(env):
    fmap, est = env
    for alpha in (math.radians(31.0), math.nan):
        with pytest.raises(InvalidParameter) as info:
            layer_at(fmap, PAPER, est, alpha)
        assert "\n" not in str(info.value)
    with pytest.raises(InvalidParameter, match="outside the map's range"):
        layer_at(fmap, PAPER, est, math.radians(31.0))


@pytest.mark.slow
def test_scene_draws_a_layer_like_its_stored_map_and_any_other_alpha(env):
    fmap, est = env
    k = fmap.alpha_index(math.pi / 12)
    stored = layer_at(fmap, PAPER, est, math.pi / 12)
    a, b = map_texture(fmap, k, "failure"), map_texture(fmap, stored, "failure")
    assert np.array_equal(a.rgba, b.rgba) and a.extent == b.extent
    m1, m2 = map_mesh(fmap, k, "conditioning"), map_mesh(fmap, stored, "conditioning")
    assert np.array_equal(m1.vertices, m2.vertices) and np.array_equal(m1.faces, m2.faces)
    off = map_texture(fmap, layer_at(fmap, PAPER, est, math.radians(22.5)), "failure")
    drawn = off.rgba[..., 3] == 255
    assert drawn.mean() > 0.3 and not np.array_equal(off.rgba, a.rgba)
