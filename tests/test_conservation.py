"""Without friction and torque, energy and both momenta are conserved (long integrations)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from snakepath import NoFriction, SnakeRobot

WORST = {}


def _integrate(robot, x0, xdot0, t_final):
    n = robot.n_coordinates
    zero = np.zeros(robot.n_links - 1)

    def rhs(t, s):
        return np.concatenate([s[n:], robot.forward_dynamics(s[:n], s[n:], zero)])

    sol = solve_ivp(
        rhs,
        (0, t_final),
        np.concatenate([x0, xdot0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0, t_final, 201),
    )
    assert sol.success, sol.message
    return sol.y[:n].T, sol.y[n:].T


@pytest.mark.parametrize("n_links", [2, 3, 4, 6, 9, 12])
def test_energy_and_momentum_conserved_without_friction(n_links):
    rng = np.random.default_rng(n_links)
    robot = SnakeRobot(n_links, 0.5, 0.15, 0.0016, NoFriction())
    x0 = np.concatenate([rng.uniform(-1, 1, n_links), [0.3, -0.2]])
    xdot0 = np.concatenate([rng.normal(0, 2.0, n_links), [0.2, 0.1]])
    xs, xdots = _integrate(robot, x0, xdot0, t_final=8.0)
    energy = np.array([robot.kinetic_energy(x, v) for x, v in zip(xs, xdots, strict=True)])
    momentum = np.array([robot.linear_momentum(v) for v in xdots])
    angular = np.array([robot.angular_momentum(x, v) for x, v in zip(xs, xdots, strict=True)])
    drift_e = np.abs(energy - energy[0]).max() / energy[0]
    drift_p = np.abs(momentum - momentum[0]).max()
    drift_l = np.abs(angular - angular[0]).max() / max(abs(angular[0]), 1e-3)
    WORST[n_links] = (drift_e, drift_p, drift_l)
    print(
        f"N={n_links}: energy rel drift {drift_e:.2e}, momentum drift {drift_p:.2e} kg m/s, "
        f"angular momentum rel drift {drift_l:.2e}"
    )
    assert drift_e < 1e-8
    assert drift_p < 1e-10
    assert drift_l < 1e-8
    # and the motion is not trivial: the joints did move a lot
    assert np.ptp(xs[:, 0]) > 0.5
