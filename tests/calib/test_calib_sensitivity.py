"""Student-t sensitivity (paper Eqs. 25-28) against scipy.stats."""

import numpy as np
import pytest
from scipy import stats

from calib.sensitivity import sensitivity, student_t
from calib.space import TABLE1_BOUNDS, ParameterSpace


@pytest.mark.parametrize("n_lower, n_upper", [(2, 2), (5, 17), (40, 33), (160, 160)])
def test_student_t_equals_scipy(n_lower, n_upper):
    rng = np.random.default_rng(n_lower * 1000 + n_upper)
    lower, upper = rng.normal(1.0, 0.3, n_lower), rng.normal(1.2, 0.5, n_upper)
    t, significance = student_t(lower, upper)
    reference = stats.ttest_ind(lower, upper, equal_var=True)
    assert t == pytest.approx(abs(reference.statistic), rel=1e-12)
    assert significance == pytest.approx(reference.pvalue, rel=1e-10)


def test_student_t_undefined_for_a_part_of_one():
    assert np.isnan(student_t(np.array([1.0]), np.array([1.0, 2.0]))).all()


def test_sensitivity_finds_the_influential_parameter():
    space = ParameterSpace.from_bounds(TABLE1_BOUNDS)
    X = space.sobol(128, seed=2)
    u = space.to_unit(X)
    rng = np.random.default_rng(0)
    F = np.column_stack(
        [3.0 * u[:, 4] + 0.3 * rng.normal(size=128), u[:, 3] ** 2 + 0.1 * u[:, 0] + 0.05 * rng.normal(size=128)]
    )
    table = sensitivity(space, X, F, ["F_S", "F_T"])
    for j, objective in enumerate(["F_S", "F_T"]):
        shares = {p: row["influence_normalised"] for p, row in table[objective].items()}
        assert sum(shares.values()) == pytest.approx(1.0)
        for i, name in enumerate(space.names):  # the split is at the range midpoint
            upper = X[:, i] >= 0.5 * (space.lower[i] + space.upper[i])
            reference = stats.ttest_ind(F[~upper, j], F[upper, j])
            assert table[objective][name]["t"] == pytest.approx(abs(reference.statistic), rel=1e-12)
            assert table[objective][name]["significance"] == pytest.approx(reference.pvalue, rel=1e-9, abs=1e-300)
    assert max(table["F_S"], key=lambda p: table["F_S"][p]["influence"]) == "cfl"
    assert table["F_S"]["cfl"]["influence_normalised"] > 0.4
    assert max(table["F_T"], key=lambda p: table["F_T"][p]["influence"]) == "coefh"
    median = sensitivity(space, X, F, ["F_S", "F_T"], split="median")
    assert median["F_S"]["cfl"]["n_lower"] == median["F_S"]["cfl"]["n_upper"] == 64
