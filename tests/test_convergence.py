"""Grid convergence (tibm.analysis.convergence): the observed order, the Richardson limit and
the grid convergence index against sequences whose convergence is known exactly."""

import math

import pytest

from tibm.analysis.convergence import grid_convergence_index, observed_order, richardson_limit

N = [512, 768, 1024, 1536]  # the study's grids and the deflection section's finest: uneven ratios


def test_observed_order_and_richardson_limit_recover_a_known_convergence():
    """v_n = v + C n^-p on uneven grid ratios: the order and the limit come back; diverging or
    too slow a sequence gets None."""
    for p, c in ((2.0, -3.0e4), (1.5, 800.0), (3.0, -2.0e7)):
        v = [0.7 + c * k ** -p for k in N]
        for i in range(2, 4):
            assert observed_order(N[i - 2:i + 1], v[i - 2:i + 1]) == pytest.approx(p, rel=1e-9)
        assert richardson_limit(N, v, p) == pytest.approx(0.7, rel=1e-12)
    assert observed_order(N[:3], [1.0, 1.2, 1.1]) is None           # the differences change sign
    assert observed_order(N[:3], [1.0 + k ** -0.1 for k in N[:3]]) is None  # order 0.1: below 0.5


def test_the_gci_of_a_second_order_sequence_is_its_error_times_the_safety_factor():
    """phi_n = 2 + 4e3 n^-2 on 512, 768, 1024: observed order 2, the limit 2, and each grid's GCI
    1.25 |phi_n - 2| / phi_n exactly (the coarsest from its own pair: the same limit)."""
    n = N[:3]
    v = [2.0 + 4e3 * k ** -2.0 for k in n]
    g = grid_convergence_index(n, v)
    assert g["order"] == pytest.approx(2.0, rel=1e-9) and g["order_used"] == pytest.approx(2.0, rel=1e-9)
    assert g["safety"] == 1.25 and g["monotone"] and g["limit"] == pytest.approx(2.0, rel=1e-12)
    for gci, x in zip(g["gci"], v):
        assert gci == pytest.approx(1.25 * (x - 2.0) / x, rel=1e-9)
    assert g["gci"][0] > g["gci"][1] > g["gci"][2] > 0  # the coarser, the more uncertain


def test_a_faster_observed_order_is_not_credited_beyond_the_formal_order():
    """A third-order sequence: the GCI takes order 2, so that it bounds the true error with more
    than the 1.25 margin on every grid."""
    n = N[:3]
    v = [1.0 + 5e6 * k ** -3.0 for k in n]
    g = grid_convergence_index(n, v)
    assert g["order"] == pytest.approx(3.0, rel=1e-9) and g["order_used"] == 2.0
    for gci_abs, x in zip(g["gci_abs"], v):
        assert gci_abs > 1.25 * (x - 1.0)


def test_an_oscillating_sequence_gets_the_larger_safety_factor():
    n = N[:3]
    g = grid_convergence_index(n, [1.00, 1.10, 1.05])
    assert g["order"] is None and not g["monotone"] and g["safety"] == 3.0 and g["order_used"] == 2.0
    # from the finest pair at order 2: 3 |1.05 - limit|, limit = 1.05 - 0.05 / ((1024 / 768)^2 - 1)
    limit = 1.05 - 0.05 / ((1024 / 768) ** 2 - 1)
    assert g["gci_abs"][2] == pytest.approx(3.0 * abs(1.05 - limit), rel=1e-12)
    same = grid_convergence_index(n, [0.5, 0.5, 0.5])
    assert same["gci"] == [0.0, 0.0, 0.0]
    zero = grid_convergence_index(n, [0.0, 0.0, 0.0])
    assert all(math.isnan(x) for x in zero["gci"]) and zero["gci_abs"] == [0.0, 0.0, 0.0]


def test_grids_out_of_order_are_refused():
    with pytest.raises(ValueError, match=r"grids: got \[1024.0, 768.0, 512.0\]; three cell counts, coarse to fine"):
        grid_convergence_index([1024, 768, 512], [1.0, 1.1, 1.2])
