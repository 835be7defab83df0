"""Gymnasium environments: the slung-load task on the simulator's compiled kernels.

``pip install 'slungload[rl]'`` brings Gymnasium. Importing this package registers
``slungload/SlungLoad-v0`` (also declared as a ``gymnasium.envs`` entry point), so
``gymnasium.make("slungload/SlungLoad-v0", action_mode="residual")`` works after
``import slungload.envs``. See ``docs/envs.md``.
"""

from __future__ import annotations

from slungload._extras import require_extra

# before the modules that import it: a missing Gymnasium names the extra to install
require_extra("rl", "slungload.envs (the Gymnasium environments)")

from slungload.envs.env import DEFAULT_REWARD_WEIGHTS, SlungLoadEnv, observation_names  # noqa: E402
from slungload.envs.vector import SlungLoadVectorEnv  # noqa: E402

__all__ = [
    "DEFAULT_REWARD_WEIGHTS", "ENV_ID", "SlungLoadEnv", "SlungLoadVectorEnv",
    "observation_names", "register_envs",
]  # fmt: skip

ENV_ID = "slungload/SlungLoad-v0"


def register_envs() -> None:
    """Register ``slungload/SlungLoad-v0`` with Gymnasium (once; the entry point calls it)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="slungload.envs.env:SlungLoadEnv",
            vector_entry_point="slungload.envs.vector:SlungLoadVectorEnv",
        )


register_envs()
