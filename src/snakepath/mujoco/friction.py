"""The paper's ground friction (eq. 12-17) inside MuJoCo, through the passive-force callback.

For every link the velocity of its centre is read from MuJoCo's own state (``data.cvel``,
``data.xpos``, ``data.xmat``; not from snakepath's kinematics), resolved in the link frame
``(v_t, v_n)`` (eq. 13), passed to the robot's :class:`~snakepath.model.FrictionModel`, and the
force ``-R_i f^{link,i}`` (eq. 17) is applied at the link centre with
``mujoco.mj_applyFT`` into ``data.qfrc_passive``. MuJoCo calls the passive callback in every
``mj_forward``, so each RK4 stage sees the friction of its own stage state.

``mujoco.set_mjcb_passive`` is process-global. :func:`passive_friction` installs one dispatcher
callback for as long as at least one model is registered, routes each call to the friction of
*that* model (other models fall through to whatever callback was installed before) and restores
the previous callback when the last context exits. It is not thread-safe across threads that
step different models concurrently (neither is MuJoCo's global callback).
"""

from __future__ import annotations

import contextlib
import threading

import numpy as np

from .mapping import link_body_ids

__all__ = ["FrictionScope", "LinkFriction", "passive_friction"]


class LinkFriction:
    """Friction of ``robot`` applied to the exported MuJoCo ``model`` (callable as a callback).

    Parameters
    ----------
    model : mujoco.MjModel
        A model from :func:`snakepath.mujoco.export_mjcf` of ``robot``.
    robot : SnakeRobot
        Its ``friction`` and ``mass`` give the law; any :class:`FrictionModel` works.
    """

    def __init__(self, model, robot):
        self.robot = robot
        self.body_ids = link_body_ids(model)
        if len(self.body_ids) != robot.n_links:
            raise ValueError(f"model has {len(self.body_ids)} links, robot {robot.n_links}")
        self.root_ids = np.asarray(model.body_rootid)[self.body_ids]
        self._zero = np.zeros(3)

    def link_frame_velocities(self, model, data) -> tuple[np.ndarray, np.ndarray]:
        """``(v_t, v_n)`` of every link centre (eq. 13) from MuJoCo's ``cvel``, m/s, (N,) each.

        ``cvel`` is ``[omega, v]`` in world orientation at the subtree CM of the root body, so
        the centre moves with ``v + omega x (x_i - c_root)``.

        Parameters
        ----------
        model : mujoco.MjModel
            A model exported by :func:`snakepath.mujoco.export_mjcf`.
        data : mujoco.MjData
            Its data, after ``mj_forward`` or a step.

        Returns
        -------
        v_t, v_n : ndarray, shape (N,)
            Along and across each link, m/s.
        """
        ids = self.body_ids
        cvel = data.cvel[ids]
        r = data.xpos[ids] - data.subtree_com[self.root_ids]
        v = cvel[:, 3:] + np.cross(cvel[:, :3], r)
        axes = data.xmat[ids].reshape(-1, 3, 3)  # columns: link x (tangent), y (normal), z
        v_t = np.einsum("bi,bi->b", axes[:, :, 0], v)
        v_n = np.einsum("bi,bi->b", axes[:, :, 1], v)
        return v_t, v_n

    def link_forces_world(self, model, data) -> np.ndarray:
        """Force acting on each link, ``-R_i f^{link,i}`` in the world frame, N, shape (N, 3).

        Parameters
        ----------
        model : mujoco.MjModel
            A model exported by :func:`snakepath.mujoco.export_mjcf`.
        data : mujoco.MjData
            Its data, after ``mj_forward`` or a step.

        Returns
        -------
        ndarray, shape (N, 3)
            N.
        """
        v_t, v_n = self.link_frame_velocities(model, data)
        f_t, f_n = self.robot.friction.link_forces(v_t, v_n, self.robot.mass)
        axes = data.xmat[self.body_ids].reshape(-1, 3, 3)
        return -(axes[:, :, 0] * np.asarray(f_t)[:, None] + axes[:, :, 1] * np.asarray(f_n)[:, None])

    def __call__(self, model, data) -> None:
        import mujoco

        forces = self.link_forces_world(model, data)
        xpos = data.xpos
        for force, body in zip(forces, self.body_ids, strict=True):
            mujoco.mj_applyFT(model, data, force, self._zero, xpos[body], int(body), data.qfrc_passive)


_lock = threading.Lock()
_registry: dict[int, list[LinkFriction]] = {}
_previous: list = []  # the callback that was installed before ours (at most one entry)


def _dispatch(model, data) -> None:
    appliers = _registry.get(model._address)
    if appliers:
        appliers[-1](model, data)
    elif _previous and _previous[0] is not None:
        _previous[0](model, data)


@contextlib.contextmanager
def passive_friction(model, robot):
    """Context in which every ``mj_forward``/``mj_step`` of ``model`` applies ``robot``'s friction.

    Nestable and re-entrant; the innermost registration for a model wins. The process-global
    passive callback is restored when the last context exits.


    Parameters
    ----------
    model : mujoco.MjModel
        A model exported by :func:`snakepath.mujoco.export_mjcf`.
    robot : SnakeRobot
        Whose friction law is applied.

    Yields
    ------
    LinkFriction
        The applier (handy for reading the friction forces).
    """
    import mujoco

    applier = LinkFriction(model, robot)
    key = model._address
    with _lock:
        if not _registry:
            _previous[:] = [mujoco.get_mjcb_passive()]
            mujoco.set_mjcb_passive(_dispatch)
        _registry.setdefault(key, []).append(applier)
    try:
        yield applier
    finally:
        with _lock:
            stack = _registry[key]
            stack.remove(applier)
            if not stack:
                del _registry[key]
            if not _registry:
                mujoco.set_mjcb_passive(_previous[0] if _previous else None)
                _previous.clear()


class FrictionScope:
    """Base of the MuJoCo plants: ``with plant:`` keeps :func:`passive_friction` of
    ``(self.model, friction robot)`` installed; nested ``with`` blocks share one installation.

    A subclass sets ``self.model`` and ``self.data`` and calls :meth:`_init_scope` with the
    robot whose friction law MuJoCo's passive callback applies (None: no callback).
    """

    def _init_scope(self, friction_robot) -> None:
        self._friction_robot = friction_robot
        self._stack = contextlib.ExitStack()
        self._depth = 0

    def __enter__(self):
        if self._depth == 0 and self._friction_robot is not None:
            self._stack.enter_context(passive_friction(self.model, self._friction_robot))
        self._depth += 1
        return self

    def __exit__(self, *exc) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._stack.close()

    @property
    def time(self) -> float:
        """MuJoCo's clock, s."""
        return float(self.data.time)
