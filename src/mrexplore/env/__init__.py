"""Reinforcement-learning environments over the simulator (``pip install mrexplore[rl]``).

:class:`ExplorationEnv` is a PettingZoo ``ParallelEnv`` with one agent per robot;
:class:`ExplorationGymEnv` is a single-agent Gymnasium environment (one robot, or a central
agent choosing for the whole team); ``docs/rl.md`` documents spaces, reward, seeding and
decision points. This is a top layer: nothing else in the package imports it.
"""

try:
    import gymnasium  # noqa: F401
    import pettingzoo  # noqa: F401
except ImportError as exc:  # the optional extra is missing: say how to get it
    raise ImportError(f"mrexplore.env needs pettingzoo and gymnasium ({exc}); "
                      "install them with: pip install 'mrexplore[rl]'") from exc

from mrexplore.env.config import EnvConfig
from mrexplore.env.parallel import ExplorationEnv
from mrexplore.env.single import GYM_ID, ExplorationGymEnv, register_envs

__all__ = ["GYM_ID", "EnvConfig", "ExplorationEnv", "ExplorationGymEnv", "register_envs"]
