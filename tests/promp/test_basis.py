import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.promp import RBFBasis


@pytest.mark.parametrize("m", [2, 20, 25, 35])
def test_basis_is_a_partition_of_unity_peaking_at_its_centres(m):
    basis = RBFBasis(m)
    phases = np.linspace(0, 1, 101)
    values = basis(phases)
    assert values.shape == (101, m)
    np.testing.assert_allclose(values.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(values > 0)
    # Each basis is largest at its own centre.
    at_centres = basis(basis.centres)
    assert np.array_equal(np.argmax(at_centres, axis=1), np.arange(m))


def test_default_width_is_the_centre_spacing_and_neighbours_overlap():
    basis = RBFBasis(25)
    assert basis.width == pytest.approx(1 / 24)
    values = basis(basis.centres[10])
    assert values[11] / values[10] == pytest.approx(np.exp(-0.5))


def test_scalar_and_array_evaluations_agree_and_far_phases_stay_finite():
    basis = RBFBasis(30, width=0.01)
    np.testing.assert_allclose(basis(0.37), basis(np.array([0.37]))[0])
    far = basis(np.array([-3.0, 4.0]))
    assert np.all(np.isfinite(far))
    np.testing.assert_allclose(far.sum(axis=1), 1.0)


@pytest.mark.parametrize("m,width", [(1, None), (10, 0.0), (10, -1.0), (10, float("nan"))])
def test_bad_basis_parameters_raise_config_error(m, width):
    with pytest.raises(ConfigError):
        RBFBasis(m, width)
