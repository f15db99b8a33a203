"""vhc-robust: the head-swing VHC with a disturbance observer (docs/robust.md)."""

import numpy as np
import pytest

from helpers import assert_outputs_decay_in_closed_form
from snakepath import Scenario, simulate
from snakepath.control import HeadSwingVHC, RobustVHC
from snakepath.sim import SolverOptions, simulate_system

TIGHT = SolverOptions(rtol=1e-10, atol=1e-12, sample_dt=0.05)


def _ground(controller, ct=1.0, cn=1.0, t_final=300.0):
    """The paper scenario; the plant's c_t, c_n scaled, the controller's model at the paper's."""
    data = Scenario.paper().to_dict()
    data["controller"] = {"type": controller, "model": {"friction": {"viscous": {"ct": 1.0, "cn": 10.0}}}}
    data["robot"]["friction"] = {"viscous": {"ct": 1.0 * ct, "cn": 10.0 * cn}}
    data["simulation"]["t_final"] = t_final
    return Scenario.from_dict(data)


def test_on_its_own_ground_the_outputs_decay_in_closed_form():
    """d = 0, so the observer estimates nothing and (53), (59) hold exactly."""
    sc = _ground("vhc-robust")
    plant = sc.build_plant()
    ctrl = sc.build_controller(plant)
    assert isinstance(ctrl, RobustVHC) and ctrl.state_names[-4:] == ("dob_1", "dob_2", "dob_3", "dob_head")
    x0, xdot0 = sc.initial_state()
    res = simulate_system(plant, ctrl, x0, xdot0, 10.0, TIGHT)
    assert res.ok, res.message
    assert_outputs_decay_in_closed_form(res, ctrl.gains, tol=1e-6)


def test_nominal_run_is_the_head_swing_vhc():
    robust, headswing = simulate(_ground("vhc-robust")), simulate(_ground("vhc-headswing"))
    n = robust.x.shape[1]
    assert np.abs(robust.x - headswing.x[:, :n]).max() < 1e-8
    assert robust.metrics()["converged_at_s"] == pytest.approx(headswing.metrics()["converged_at_s"])


@pytest.mark.parametrize("ct, cn", [(0.3, 0.3), (0.5, 0.5), (3.0, 3.0), (0.3, 3.0)])
def test_other_ground_bounded_and_on_the_path(ct, cn):
    """Where the paper's vhc and the head-swing VHC leave the envelope or stall (0.3x, 0.5x:
    the joints spin up; 3x: no progress), the robust VHC converges."""
    robust = simulate(_ground("vhc-robust", ct, cn))
    assert robust.ok, robust.message
    assert np.abs(robust.x[:, :3]).max() < 1.5
    m = robust.metrics()
    assert m["converged_at_s"] is not None and m["converged_at_s"] < 250
    assert m["cross_track_rms_after_convergence_m"] < 0.05
    if ct == cn and ct < 1:
        assert simulate(_ground("vhc-headswing", ct, cn)).status != "completed"


def test_disturbance_bandwidth_is_validated_and_replace_keeps_the_design():
    sc = _ground("vhc-robust")
    ctrl = sc.build_controller()
    with pytest.raises(ValueError, match="disturbance_bandwidth"):
        ctrl.replace(disturbance_bandwidth=0.0)
    faster = ctrl.replace(disturbance_bandwidth=30.0)
    assert faster.swing == ctrl.swing and isinstance(faster, HeadSwingVHC)
    assert faster.packed[30] == 30.0
