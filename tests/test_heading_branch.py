"""Every controller takes the head-angle error on the branch nearest the current angle: a start
facing away from the path written as angle + pi or as angle - pi (the same physical state) gives
the same motion, and no joint is driven round by 2 pi (links through each other)."""

import math

import numpy as np
import pytest

from snakepath import Scenario, simulate


def _facing_away(controller: str, sign: int, path: dict | None = None) -> Scenario:
    data = Scenario.paper().to_dict()
    data["controller"] = {"type": controller}
    data["initial"]["theta_N"] = sign * math.pi
    # tight tolerances: the two runs take different adaptive steps (the error scale of theta_N
    # differs by 2 pi), so at the default rtol they would differ by the integration error
    data["simulation"].update(t_final=30.0, rtol=1e-11, atol=1e-12)
    if path is not None:
        data["path"] = path
    return Scenario.from_dict(data)


@pytest.mark.parametrize("controller", ["vhc", "vhc-headswing", "classic-los", "open-loop"])
def test_plus_and_minus_pi_starts_move_the_same(controller):
    plus, minus = (simulate(_facing_away(controller, s)) for s in (1, -1))
    assert plus.status == minus.status == "completed"
    shift = np.zeros(plus.x.shape[1])
    shift[plus.n_links - 1] = 2 * math.pi  # theta_N differs by 2 pi, nothing else
    assert np.abs(plus.x - minus.x - shift).max() <= 1e-9
    assert np.abs(plus.tau - minus.tau).max() <= 1e-9
    joints = plus.x[:, : plus.n_links - 1]
    assert np.abs(joints).max() < math.pi  # the gait plus a bounded offset, never a 2 pi turn
    if controller != "open-loop":
        # it turns round the short way: the mean heading ends near the path's direction (+-2 pi k)
        heading = plus.x[-1, plus.n_links - 1]
        assert abs(math.remainder(heading, 2 * math.pi)) < 1.5


def test_filtered_reference_starts_on_the_branch_of_the_head():
    """The filter (62) starts on the LOS angle's branch nearest the head angle."""
    from snakepath.control import VHCController
    from snakepath.model import SnakeRobot

    plant = SnakeRobot.paper()
    ctrl = VHCController(plant)
    for theta in (0.0, 3.0, -3.0, 7.0, 4 * math.pi + 0.2):
        x0 = np.array([0.0, 0.0, 0.0, theta, 0.0, 1.0])
        z0 = ctrl.initial_state(x0, np.zeros(6))
        assert abs(z0[3] - theta) <= math.pi
        assert math.isclose(math.remainder(z0[3] - math.atan2(-1.0, 3.0), 2 * math.pi), 0.0, abs_tol=1e-12)
