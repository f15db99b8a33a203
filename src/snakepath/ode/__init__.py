"""Compiled ODE integration that knows nothing of snake robots: the DOP853 integrator of
:mod:`.dop853`, compiled for any compiled right-hand side by
:func:`~snakepath.ode.dop853.make_integrator`, and its tableau (:mod:`.dop853_tableau`).

The lowest layer of the package with :mod:`snakepath._jit`: the closed loop (:mod:`snakepath.fast`),
the sampled loop and the head-swing design (:mod:`snakepath.control.headswing`) all integrate
with it.
"""

import lazy_loader as _lazy

__getattr__, __dir__, _ = _lazy.attach(
    __name__,
    submod_attrs={
        "dop853": ["K_OUT", "N_STATS", "STEP_TOO_SMALL", "make_integrator", "sample_grid"],
    },
)

__all__ = ["K_OUT", "N_STATS", "STEP_TOO_SMALL", "make_integrator", "sample_grid"]
