"""Kriging surrogates: interpolation, the closed-form leave-one-out error (Eq. 21), failure model."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor

from calib.analytic import pareto5_failing
from calib.config import Phase2Settings
from calib.space import TABLE1_BOUNDS, ParameterSpace
from calib.surrogate import FailureModel, Kriging

SPACE = ParameterSpace.from_bounds(TABLE1_BOUNDS)
FAST = Phase2Settings(restarts=1)


def smooth(X):
    u = SPACE.to_unit(X)
    return 2.0 + np.sin(2 * u[:, 0]) + u[:, 1] ** 2 + 0.5 * np.cos(3 * u[:, 2]) + u[:, 3] * u[:, 4]


@pytest.fixture(scope="module")
def model():
    X = SPACE.sobol(64, seed=3)
    return Kriging.fit(SPACE, X, smooth(X), FAST, seed=0)


def test_kriging_interpolates_and_predicts_a_smooth_function(model):
    assert np.allclose(model.predict(model.X), model.y, rtol=1e-5)
    X_test = SPACE.sobol(256, seed=11)
    assert np.max(np.abs(model.predict(X_test) / smooth(X_test) - 1)) < 0.02
    assert np.mean(np.abs(model.loo_error())) < 0.005  # Eq. 21, mean |eps|


def test_closed_form_loo_equals_refitting_without_each_design(model):
    U, y = SPACE.to_unit(model.X), model.y
    z = (y - y.mean()) / y.std()
    refits = []
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        gp = GaussianProcessRegressor(model.gp.kernel_, alpha=model.gp.alpha, optimizer=None).fit(U[keep], z[keep])
        refits.append(gp.predict(U[i : i + 1])[0] * y.std() + y.mean())
    assert np.allclose(model.loo_predictions(), refits, rtol=1e-8)
    assert np.allclose(model.loo_error(), (np.array(refits) - y) / y, atol=1e-8)


def test_failure_model_learns_the_failing_regions():
    def failed(X):
        return np.array([not np.isfinite(_objective(x)) for x in X])

    def _objective(x):
        try:
            return pareto5_failing(SPACE.as_dict(x))["F_T"]
        except RuntimeError:
            return np.nan

    X, X_test = SPACE.sobol(128, seed=5), SPACE.sobol(1000, seed=9)
    model = FailureModel.fit(SPACE, X, failed(X), FAST, seed=0)
    assert np.mean((model.predict(X_test) > 0.5) == failed(X_test)) > 0.93
