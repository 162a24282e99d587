"""steady_state_mu and peak_slip: broadcasting, the paper's Table 2, an independent formula."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import absrig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from numpy_mu import numpy_steady_state_mu  # noqa: E402


def test_table2_at_50_kmh() -> None:
    """mu(0.2) at 50 km/h within 0.01 of the paper's Table 2 (0.63 / 0.17 / 0.09)."""
    presets = absrig.road_presets()
    assert [(n, a, m) for n, a, m in presets] == [
        ("dry", 0.11, 0.63), ("wet", 0.5, 0.17), ("frozen", 1.0, 0.09)
    ]
    for _name, alpha, table2 in presets:
        assert abs(absrig.steady_state_mu(alpha, 50, 0.2) - table2) < 0.01


def test_an_independent_numpy_formula_gives_the_same_values() -> None:
    """The plain numpy implementation of the same formula (python/bench/numpy_mu.py) agrees
    to rounding on a grid over the whole allowed range."""
    alpha = np.array([0.05, 0.11, 0.5, 1.0, 2.0])[:, None, None]
    speed = np.array([0.1, 10.0, 50.0, 200.0])[None, :, None]
    slip = np.linspace(0, 1, 501)[None, None, :]
    ours = absrig.steady_state_mu(alpha, speed, slip)
    reference = numpy_steady_state_mu(alpha, speed, slip, absrig.friction_params())
    assert ours.shape == (5, 4, 501)
    np.testing.assert_allclose(ours, reference, rtol=1e-12, atol=1e-15)


def test_broadcasting_follows_numpy() -> None:
    alpha = np.array([0.11, 0.5, 1.0]).reshape(3, 1)
    slip = np.linspace(0, 1, 11)
    mu = absrig.steady_state_mu(alpha, 50.0, slip)
    assert mu.shape == (3, 11) and mu.dtype == np.float64
    for i in range(3):
        for j in range(11):
            assert mu[i, j] == absrig.steady_state_mu(float(alpha[i, 0]), 50.0, float(slip[j]))
    # scalars in, a numpy scalar out; lists and ints are fine; empty stays empty
    assert isinstance(absrig.steady_state_mu(0.5, 50, 0.2), np.float64)
    assert absrig.steady_state_mu([0.5], [50], [0, 1]).shape == (2,)
    assert absrig.steady_state_mu(0.5, 50, np.empty((0, 3))).shape == (0, 3)
    # a strided view is read correctly
    wide = np.linspace(0, 1, 21)
    assert np.array_equal(absrig.steady_state_mu(0.5, 50, wide[::2]), absrig.steady_state_mu(0.5, 50, slip))


def test_the_curve_properties_of_errata_1() -> None:
    """mu(0) = 0, the small-slip slope sigma0 L / 2 + sigma2 v, the locked limit g(v)/alpha +
    sigma2 v."""
    p = absrig.friction_params()
    v = 50 / 3.6
    assert absrig.steady_state_mu(0.5, 50, 0.0) == 0.0
    h = 1e-7
    slope = absrig.steady_state_mu(0.5, 50, h) / h
    assert slope == pytest.approx(p["sigma0_per_m"] * p["patch_length_m"] / 2 + p["sigma2_s_per_m"] * v, rel=1e-4)
    g = p["mu_coulomb"] + (p["mu_static"] - p["mu_coulomb"]) * np.exp(-np.sqrt(v / p["stribeck_speed_m_s"]))
    assert absrig.steady_state_mu(0.5, 50, 1.0) == pytest.approx(g / 0.5 + p["sigma2_s_per_m"] * v, rel=1e-12)


def test_peak_slip_is_the_maximum() -> None:
    """The peaks of ERRATA 2 at 50 km/h (near 0.56, 0.19, 0.12), each the maximum of a fine
    grid of the curve."""
    slip, mu = absrig.peak_slip([0.11, 0.5, 1.0], 50, return_mu=True)
    assert slip.shape == mu.shape == (3,)
    for s, expected in zip(slip, [0.56, 0.19, 0.12]):
        assert abs(s - expected) < 0.02
    grid = np.linspace(0, 1, 20001)
    for alpha, m in zip([0.11, 0.5, 1.0], mu):
        curve = absrig.steady_state_mu(alpha, 50, grid)
        assert m >= curve.max() - 1e-12
        assert m == pytest.approx(curve.max(), abs=1e-8)
    assert isinstance(absrig.peak_slip(0.5, 50), np.float64)
