"""Closed-loop tests of issue 4: the paper's straight-line run is bit-identical to before the
extensions; the speed loop reaches v_ref; a circle run converges into the measured band."""

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from snakepath import Result, Scenario, scenarios, simulate
from snakepath.control.speed import SpeedRegulator

ROOT = Path(__file__).resolve().parents[1]

#: sha256 of the arrays of ``simulate(Scenario.paper())`` for 30 s on the compiled engine, computed
#: on the code before the control laws moved into shared kernels (commit eba0b95); the order of
#: ``ARRAYS``. Bit identity holds only for the same machine code: the libraries below (LLVM's
#: code generation and NumPy's/SciPy's kernels decide the last bits) on the same CPU
#: architecture. Elsewhere the run is held to ``PAPER_30S_CHECKPOINTS`` within
#: ``PORTABLE_TOLERANCE_M`` instead (round-off differences grow slowly on this damped run). The
#: readable engine is held to the compiled one by ``REFERENCE_TOLERANCE_M`` (its old Python law
#: and the kernel differ by round-off: 2.4e-14 m).
PAPER_30S_SHA256 = "05e64c90392a39460639a12f404bee4b85d41bed5fe1ee41eafcad08f6a83611"
PAPER_30S_RECORDED_WITH = {
    "numpy": "2.4.6", "scipy": "1.17.1", "numba": "0.68.1", "llvmlite": "0.50.0", "machine": "x86_64",
}  # fmt: skip
#: ``x`` at t = 15 s and t = 30 s of the same run (the recording above), rad and m
PAPER_30S_CHECKPOINTS = {
    300: [0.8525283427690246, 0.1372791139112702, -0.054371339348093704, -0.3171079608101804,
          0.31571547636202985, 0.9816893508857222],
    600: [-0.5594686283457145, -0.36781817508634707, 0.3474310537713663, -0.2920172991797022,
          0.7360131608443783, 0.8864467922203354],
}  # fmt: skip
PORTABLE_TOLERANCE_M = 1e-9
REFERENCE_TOLERANCE_M = 1e-12
ARRAYS = ("t", "x", "xdot", "z", "tau", "y", "ydot", "cross_track", "los_angle", "path_s")


def _with(sc: Scenario, **sections) -> Scenario:
    d = sc.to_dict()
    for name, fields in sections.items():
        d[name] = {**(d.get(name) or {}), **fields}
    return Scenario.from_dict(d)


def _library_versions() -> dict:
    import platform

    import llvmlite
    import numba
    import scipy

    return {
        "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
        "llvmlite": llvmlite.__version__, "machine": platform.machine(),
    }  # fmt: skip


def test_paper_straight_line_is_bit_identical_to_before():
    r = simulate(_with(Scenario.paper(), simulation={"t_final": 30.0}))
    assert r.metadata["engine"] == "fast"
    assert r.state_names == ("phi_0", "dphi_0", "eta", "Omega_1", "Omega_2")
    assert r.v_ref is None and r.metrics()["speed_error_rel_after_settling"] is None
    assert r.metrics()["path_fraction_completed"] is None
    for k, x in PAPER_30S_CHECKPOINTS.items():  # everywhere: the recorded run within round-off
        np.testing.assert_allclose(r.x[k], x, rtol=0, atol=PORTABLE_TOLERANCE_M)
    if _library_versions() == PAPER_30S_RECORDED_WITH:  # the recording's libraries: bit for bit
        h = hashlib.sha256()
        for k in ARRAYS:
            h.update(np.ascontiguousarray(getattr(r, k)).tobytes())
        assert h.hexdigest() == PAPER_30S_SHA256
    ref = simulate(_with(Scenario.paper(), simulation={"t_final": 30.0}), engine="reference")
    assert np.abs(ref.x - r.x).max() <= REFERENCE_TOLERANCE_M


def test_speed_loop_reaches_v_ref_within_10_percent(tmp_path):
    sc = _with(
        Scenario.paper(),
        initial={"p": [0.0, 0.0]},
        speed={"v_ref": 0.035},
        simulation={"t_final": 90.0, "sample_dt": 0.1},
    )
    r = simulate(sc)
    assert r.ok, r.message
    err = r.metrics()["speed_error_rel_after_settling"]
    assert err is not None and err <= 0.10, err
    # the loop did act: omega left the paper's 80 deg/s towards v_ref / speed_per_omega
    assert r.state("omega")[-1] > math.radians(85)
    # v_ref survives a save/load round trip; a file without it still loads
    loaded = Result.load(r.save(tmp_path / "r.npz"))
    assert np.array_equal(loaded.v_ref, r.v_ref) and loaded.metrics() == r.metrics()
    with np.load(tmp_path / "r.npz") as data:
        old = {k: data[k] for k in data.files if k != "v_ref"}
    np.savez(tmp_path / "old.npz", **old)
    assert Result.load(tmp_path / "old.npz").v_ref is None


def test_circle_run_converges_into_the_measured_band():
    """The shipped circle scenario: measured RMS 0.023 m after convergence at 216 s (docs)."""
    r = simulate(scenarios.load("circle"))
    assert r.ok, r.message
    m = r.metrics()
    assert m["converged_at_s"] is not None and m["converged_at_s"] < 270
    assert m["cross_track_rms_after_convergence_m"] <= 0.035
    # the tracked arc length only grows (no branch jumps) and the LOS angle is continuous
    assert np.diff(r.path_s).min() > -0.01
    assert np.abs(np.diff(r.los_angle)).max() < 0.05
    assert 0.5 < m["path_fraction_completed"] < 1.0


def test_speed_regulator_bounds_and_anti_windup():
    reg = SpeedRegulator(v_ref=0.5, omega_max=2.0)  # unreachable: omega saturates
    state = np.array([0.01, 0.01, 0.3, 2.0])
    dot, _, v_ref = reg.derivative(0.0, state, 0.01)
    assert v_ref == 0.5 and dot[2] == 0.0  # no integration while saturated and pushing out
    omega, domega = reg.frequency(0.0, state)
    assert omega == 2.0 and domega == 0.0
    low = SpeedRegulator(v_ref=((0.0, 0.02), (10.0, 0.001)), omega_min=0.5)
    dot, _, _ = low.derivative(20.0, np.array([0.02, 0.02, -0.1, 0.5]), 0.02)
    assert dot[2] == 0.0 and low.frequency(20.0, [0.02, 0.02, -0.1, 0.5])[0] == 0.5
    dot, _, _ = low.derivative(5.0, np.array([0.01, 0.01, 0.0, 1.0]), 0.01)
    assert dot[2] == pytest.approx(0.01)  # inside the bounds: integrates the error
    with pytest.raises(ValueError, match="v_ref"):
        SpeedRegulator(v_ref=-0.1)
