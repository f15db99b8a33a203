"""A Gymnasium environment: path following for learning agents, the VHC as the baseline
(docs/gym.md). Needs the ``gym`` extra (``pip install -e '.[gym]'``).

Importing this package registers ``snakepath/PathFollowing-v0``::

    import gymnasium
    import snakepath.gym

    env = gymnasium.make("snakepath/PathFollowing-v0", scenario="path_following", action="torque")
    envs = gymnasium.make_vec("snakepath/PathFollowing-v0", num_envs=8)  # SnakePathVectorEnv

:class:`SnakePathEnv` is one environment; :class:`SnakePathVectorEnv` steps a batch of them in
one compiled call; :mod:`snakepath.gym.policies` holds the reference controllers as policies.
"""

from __future__ import annotations

from .._extras import needs_extra

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError(needs_extra("snakepath.gym", "gym", "Gymnasium")) from exc

from .env import SnakePathEnv
from .task import DEFAULT_REWARD_WEIGHTS, DEFAULT_SCENARIO, EnvConfigError
from .vector import SnakePathVectorEnv

__all__ = [
    "DEFAULT_REWARD_WEIGHTS",
    "DEFAULT_SCENARIO",
    "ENV_ID",
    "EnvConfigError",
    "SnakePathEnv",
    "SnakePathVectorEnv",
]

#: the registered id
ENV_ID = "snakepath/PathFollowing-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="snakepath.gym.env:SnakePathEnv",
        vector_entry_point="snakepath.gym.vector:SnakePathVectorEnv",
    )
