"""The one driver of the compiled closed loops (ground, :mod:`.loop`; water, :mod:`.water`):
:class:`LoopDriver`, the chunked integration with changes of ground, progress callbacks
and Ctrl-C that :class:`snakepath.fast.CompiledLoop` and :class:`snakepath.fast.water.WaterLoop`
share. A loop supplies its packed arrays and its right-hand side; nothing else differs.

The right-hand side is compiled once, on its own: the stepper
(:func:`snakepath.ode.dop853.make_native_integrator`) and the outputs kernel
(:func:`snakepath.fast.loop.make_outputs_kernel` with ``rhs=None``) are one compiled kernel
each for every loop and call it through its address (:func:`snakepath._jit.call_native`),
instead of each compiling its whole call tree again into themselves.
"""

from __future__ import annotations

import math

import numpy as np

from .._aside import compile_aside
from .._jit import compiled, native_address
from ..ode.dop853 import N_STATS, make_native_integrator
from ..paths.kernels import KIND, for_kind
from .loop import (
    D_FN,
    D_MAX_STATE,
    FN_LAW,
    N_D,
    closed_loop_rhs,
    make_outputs_kernel,
    native_calls,
    native_rhs,
)
from .status import STATUS_NAMES, status_message


def _outputs():
    """The outputs kernel of every loop (its right-hand side by address)."""
    return make_outputs_kernel(None, "outputs_native")


class LoopDriver:
    """Integration and outputs of a packed closed loop; subclasses set the packed arrays
    (``pp``, ``pc``, ``C``, ``P``, ``work``, ``D``), ``n_links``, ``n_states`` and the class
    attribute ``rhs_kernel`` (``outputs_kernel``, the loop's own outputs kernel with its
    right-hand side compiled in, is there for direct use; the driver does not call it)."""

    rhs_kernel = None
    outputs_kernel = None

    def _pack(self, plant, controller, max_state, pack, make_work) -> None:
        """Fill the packed arrays with ``pack(robot)`` and ``make_work(n_links)``."""
        self.n_links = plant.n_links
        self.pp = pack(plant)
        self.pc = pack(controller.model)
        self.C = np.array(controller.packed)
        self.P = np.ascontiguousarray(controller.guidance.path.pack(), dtype=np.float64)
        self.work = make_work(plant.n_links)
        self.D = np.zeros(N_D)
        self.D[D_MAX_STATE] = max_state
        self.n_states = 2 * (plant.n_links + 2) + len(controller.state_names)
        rhs, self._native, self._linked = type(self).rhs_kernel, [], True
        if rhs is closed_loop_rhs:  # its heavy kernels by address, each compiled on its own
            y = np.empty(self.n_states)
            calls = native_calls(y, self.pp, self.pc, self.C, self.P, self.work, self.D)
            rhs, self._linked = native_rhs(), False
            self._native = [(for_kind(k, self.P[KIND]), args, restype) for k, args, restype in calls]
        # the loop of this path kind only: a run compiles no other kind's projection
        self._rhs = for_kind(rhs, self.P[KIND])
        self._aside = compile_aside(self.aside_jobs())  # from an empty cache only

    def rhs_into(self, t, s, out) -> int:
        """``out = s'``; returns the status code (0 = fine).

        Parameters
        ----------
        t : float
            Time, s.
        s : ndarray, shape (n_states,)
            Closed-loop state ``[x, xdot, z]`` (float64, contiguous).
        out : ndarray, shape (n_states,)
            Receives ``s'`` (NaN where the status is nonzero).

        Returns
        -------
        int
            A status code of :mod:`.loop` (``STATUS_NAMES`` maps it to a status).
        """
        if not self._linked:
            self._link()
        return self._rhs(float(t), s, self.pp, self.pc, self.C, self.P, self.work, self.D, out)

    def rhs(self, t, s) -> np.ndarray:
        """``s'`` as a new array (NaN where the status is nonzero).

        Parameters
        ----------
        t : float
            Time, s.
        s : array_like, shape (n_states,)
            Closed-loop state ``[x, xdot, z]``.

        Returns
        -------
        ndarray, shape (n_states,)
        """
        out = np.empty(self.n_states)
        self.rhs_into(t, np.ascontiguousarray(s, dtype=np.float64), out)
        return out

    def integrate(self, s0, t_final, t_eval, rtol=1e-8, atol=1e-9, max_step=math.inf, *, max_steps=4000,
                  switches=(), after_chunk=None):  # fmt: skip
        """Integrate from ``t = 0`` in chunks of ``max_steps`` accepted steps.

        ``switches``: ``(t, pp)`` pairs; from time ``t`` on the plant's packed parameters are
        ``pp`` (a change of ground: the integration stops exactly at ``t`` and restarts).
        ``after_chunk(t_reached, n_samples, samples)`` runs between chunks (progress, the
        physical envelope); returning a ``(k, status, message)`` stops the run keeping the first
        ``k`` samples. Ctrl-C between chunks stops it too (status ``"interrupted"``).

        Parameters
        ----------
        s0 : array_like, shape (n_states,)
            Initial closed-loop state ``[x0, xdot0, z0]``.
        t_final : float
            End time, s.
        t_eval : array_like, shape (T,)
            Increasing sample times in ``[0, t_final]``, s (e.g. :func:`~snakepath.ode.dop853.sample_grid`).
        rtol, atol : float
            Tolerances of the step-size control (``rtol`` at least 100 machine epsilons).
        max_step : float
            Largest step, s.
        max_steps : int
            Accepted steps per compiled chunk.
        switches : sequence of (float, ndarray)
            ``(t, pp)``: from time ``t`` on the plant's packed parameters are ``pp``.
        after_chunk : callable, optional
            ``after_chunk(t_reached, n_samples, samples) -> (k, status, message) or None``.

        Returns
        -------
        t : ndarray, shape (k,)
            The sample times reached, s.
        S : ndarray, shape (k, n_states)
            The states at ``t``.
        status : str
            A :class:`snakepath.sim.Status` value (``STATUS_NAMES``) or ``"interrupted"``.
        message : str
            Why the run ended, one line.
        info : dict
            ``nfev``, ``n_steps`` (accepted), ``n_rejected``.
        """
        s0 = np.ascontiguousarray(s0, dtype=np.float64)
        if s0.shape != (self.n_states,):
            raise ValueError(f"s0 must have {self.n_states} entries (got shape {s0.shape})")
        t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
        samples = np.empty((len(t_eval), s0.shape[0]))
        y = s0.copy()
        f = np.empty_like(y)
        stats = np.zeros(N_STATS)
        step = make_native_integrator()
        rtol = max(float(rtol), 100 * np.finfo(float).eps)
        code, k = 0, 0
        status = message = None
        pending = sorted(
            ((float(t), np.ascontiguousarray(pp, dtype=np.float64)) for t, pp in switches if t < t_final),
            key=lambda item: item[0],
        )
        pp = self.pp
        try:
            try:  # this process's compiles first, then the kernels compiled aside (from an empty cache)
                fn = self._rhs_address(y)
                compiled(step, pp, self.pc, self.C, self.P, self.work, self.D, y, f, stats, 0.0, t_eval,
                         samples, rtol, 0.0, 0.0, 0, fn)  # fmt: skip
                self._link()
            except BaseException:
                if self._aside is not None:
                    self._aside.wait()
                raise
            while True:
                end = pending[0][0] if pending else float(t_final)
                code, k = step(
                    pp, self.pc, self.C, self.P, self.work, self.D, y, f, stats, end, t_eval,
                    samples, rtol, float(atol), float(max_step), int(max_steps), fn,
                )  # fmt: skip
                if after_chunk is not None:
                    stop = after_chunk(stats[0], k, samples)
                    if stop is not None:
                        k, status, message = stop
                        break
                if code == 0 and pending and stats[0] >= end:  # the ground changes here: new plant, restart
                    pp = pending.pop(0)[1]
                    stats[2] = 0.0
                    continue
                if code != 0 or stats[0] >= t_final:
                    break
        except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM raised as one by the CLI
            why = "interrupted (SIGTERM)" if type(exc).__name__ == "Terminated" else "interrupted (Ctrl-C)"
            status, message = "interrupted", f"{why} at t = {stats[0]:.6g} s"
        if status is None:
            status = STATUS_NAMES[int(code)]
            message = self._message(int(code), stats)
        info = {"nfev": int(stats[3]), "n_steps": int(stats[4]), "n_rejected": int(stats[5])}
        return t_eval[:k], samples[:k], status, message, info

    def aside_jobs(self) -> list:
        """What another core compiles from an empty cache while this process compiles the
        rest of the run (:func:`compile_aside`, started when the loop is made). The ground
        loop: the partial linearization, the linearizing torques and the plant, which its
        right-hand side calls by address, then the outputs kernel; this process compiles the
        control law and the path kernels meanwhile (the controller's initial state needs them
        first), then the right-hand side and the stepper. Another loop: the outputs kernel and
        the stepper. The split is the fastest of those measured (``benchmarks/cold_start.py``:
        the wall time of the first run).

        Returns
        -------
        list of (Kernel, tuple)
            Each kernel with example arguments (or Numba types) of its call.
        """
        arrays = (self.pp, self.pc, self.C, self.P, self.work)
        y, t = np.empty(self.n_states), np.empty(2)
        S, stats = np.empty((2, self.n_states)), np.zeros(N_STATS)
        outputs = (_outputs(), (t, S, *arrays, S, S, S, t, t, t, t, 0, self.D))
        if self._native:  # the control law: this process's (the initial state calls it)
            return [
                *((k, args) for i, (k, args, _) in enumerate(self._native) if i != FN_LAW),
                outputs,
            ]
        step = (make_native_integrator(), (*arrays, self.D, y, y, stats, 0.0, t, S, 0.0, 0.0, 0.0, 0, 0))
        return [outputs, step]

    def _link(self) -> None:
        """Write the addresses of the kernels the right-hand side calls by address into
        ``D[D_FN:]`` (:func:`snakepath.fast.loop.native_rhs`; compiling or loading them), once."""
        if not self._linked:
            for i, (k, args, restype) in enumerate(self._native):
                self.D[D_FN + i] = native_address(k, *args, restype=restype)
            self._linked = True

    def _address(self, s) -> int:
        """The address of the loop's compiled right-hand side for the stepper and the outputs
        kernel, which call it through it (:func:`snakepath._jit.call_native`), with the
        addresses it calls through in ``D``."""
        fn = self._rhs_address(s)
        self._link()
        return fn

    def _rhs_address(self, s) -> int:
        return native_address(self._rhs, 0.0, s, self.pp, self.pc, self.C, self.P, self.work, self.D, s)

    def _message(self, code, stats) -> str:
        return status_message(code, stats, self.D)

    def outputs(self, t, S):
        """``(tau, y, ydot, cross_track, los_angle, path_s, v_ref)`` at every sample.

        Parameters
        ----------
        t : array_like, shape (T,)
            Sample times, s.
        S : ndarray, shape (T, n_states)
            Closed-loop states at ``t``.

        Returns
        -------
        tau : ndarray, shape (T, N-1)
            Joint torques, N m.
        y, ydot : ndarray, shape (T, N)
            Constraint errors (eq. 47) and their rates (eq. 49), rad and rad/s.
        cross_track : ndarray, shape (T,)
            Signed distance of the CM from the path, m.
        los_angle : ndarray, shape (T,)
            Guidance angle (eq. 44 or integral LOS), rad.
        path_s : ndarray, shape (T,)
            Arc length of the CM's projection on the path, m.
        v_ref : ndarray, shape (T,)
            Commanded speed, m/s (0 without a speed loop).

        Rows where the controller is undefined or the state not finite are NaN.
        """
        T, n = len(t), self.n_links
        tau, y, ydot = np.empty((T, n - 1)), np.empty((T, n)), np.empty((T, n))
        e, los, path_s, v_ref = np.empty(T), np.empty(T), np.empty(T), np.empty(T)
        t = np.ascontiguousarray(t, dtype=np.float64)
        arrays = (self.pp, self.pc, self.C, self.P, self.work, tau, y, ydot, e, los, path_s, v_ref)
        S = np.ascontiguousarray(S, dtype=np.float64)
        fn = self._address(S[0] if len(S) else np.empty(self.n_states))
        _outputs()(t, S, *arrays, fn, self.D.copy())
        if self._aside is not None:  # every kernel of the run is there: let the process aside go
            self._aside.wait()
        return tau, y, ydot, e, los, path_s, v_ref
