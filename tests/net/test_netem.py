"""netem's pareto and paretonormal distributions (iproute2 tables, sch_netem tabledist)."""

import numpy as np
import pytest
from scipy.special import ndtri

from teleoplog.net import ParetoDelay, ParetoNormalDelay
from teleoplog.net.netem import NETEM_DIST_SCALE, netem_table

MS = 1_000_000
QUANTILES = np.array([0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95])


def pareto_quantile(q):
    """Pareto(shape 3, scale 1) shifted to mean 0 and scaled by 4/3, as iproute2 does."""
    return 4.0 / 3.0 * ((1.0 - q) ** (-1.0 / 3.0) - 1.5)


@pytest.mark.parametrize("name", ["pareto", "normal", "paretonormal"])
def test_tables_are_int16_fixed_point_and_increasing(name):
    table = netem_table(name)
    assert table.size == 4096
    assert np.all(np.diff(table) >= 0)
    assert table.max() <= 32767 / NETEM_DIST_SCALE and table.min() >= -32768 / NETEM_DIST_SCALE
    np.testing.assert_array_equal(table * NETEM_DIST_SCALE, np.rint(table * NETEM_DIST_SCALE))


def test_normal_table_is_the_standard_normal_quantile():
    table = netem_table("normal")
    j = (QUANTILES * 4096).astype(int)
    np.testing.assert_allclose(table[j], ndtri((4 * j + 0.5) / 16384), atol=2e-4)


def test_pareto_delays_follow_the_pareto_quantiles():
    mean, jitter = 100 * MS, 20 * MS
    delays = ParetoDelay(mean, jitter).sample(200_000, np.random.default_rng(5)).astype(float)
    expected = mean + jitter * pareto_quantile(QUANTILES)
    np.testing.assert_allclose(np.quantile(delays, QUANTILES), expected, rtol=0, atol=0.02 * jitter)
    # the Pareto law is bounded below by its scale: t >= 4/3 (1 - 1.5) = -2/3
    assert delays.min() >= mean - 2.0 / 3.0 * jitter - 1
    assert np.mean(delays) > np.median(delays)  # heavy right tail


def test_paretonormal_combines_quantile_by_quantile():
    """0.25 normal + 0.75 pareto at the same quantile (paretonormal.c), not a sum of draws."""
    mean, jitter = 100 * MS, 20 * MS
    delays = ParetoNormalDelay(mean, jitter).sample(200_000, np.random.default_rng(6))
    expected = mean + jitter * (0.25 * ndtri(QUANTILES) + 0.75 * pareto_quantile(QUANTILES))
    # tolerance: sampling error of the 95 % quantile + one step of the 4096-entry table
    np.testing.assert_allclose(np.quantile(delays.astype(float), QUANTILES), expected,
                               rtol=0, atol=0.02 * jitter)
    # an independent sum would have std sqrt(1/16 + 9/16 var_pareto); the comonotone mix
    # is wider: std = 1/4 + 3/4 std_pareto (before the int16 clip of the tail)
    independent = np.sqrt(0.25**2 + 0.75**2 * netem_table("pareto").var())
    assert delays.std() > 1.05 * jitter * independent


def test_paretonormal_is_between_its_parts():
    mix, pareto, normal = (netem_table(n) for n in ("paretonormal", "pareto", "normal"))
    assert normal.min() < mix.min() < pareto.min()   # the normal part reaches below -2/3
    assert normal.max() < mix.max() < pareto.max()
