"""Shared checks for the tests: closed-form responses and scenario-error assertions."""

import numpy as np
import pytest
from scipy.linalg import expm

from snakepath import Scenario, ScenarioError


def second_order_response(y0, yd0, kp, kd, t):
    """y(t) of y'' + kd y' + kp y = 0 from (y0, yd0): eq. (53) and (59) of the paper."""
    A = np.array([[0.0, 1.0], [-kp, -kd]])
    return np.array([(expm(A * tk) @ [y0, yd0])[0] for tk in t])


def assert_outputs_decay_in_closed_form(result, gains, tol=1e-6):
    """Every joint output follows (53) with (kp, kd), the head output (59) with the head gains."""
    for i in range(result.n_links - 1):
        expected = second_order_response(result.y[0, i], result.ydot[0, i], gains.kp, gains.kd, result.t)
        assert np.abs(result.y[:, i] - expected).max() <= tol, f"joint {i + 1}"
    expected = second_order_response(
        result.y[0, -1], result.ydot[0, -1], gains.kp_head, gains.kd_head, result.t
    )
    assert np.abs(result.y[:, -1] - expected).max() <= tol, "head"


def assert_scenario_error_names(tmp_path, field, text):
    """Loading ``text`` as a scenario file raises a one-line ScenarioError naming ``field``."""
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(f)
    message = str(info.value)
    assert field in message, message
    assert "\n" not in message
