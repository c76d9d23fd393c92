"""A single-agent Gymnasium environment over :class:`~mrexplore.env.parallel.ExplorationEnv`.

With one robot the spaces are that robot's own. With a team, one central agent chooses for all:
each observation key gains a leading robot axis, the action is one per robot
(``MultiDiscrete`` for frontier actions, ``Box(-1, 1, (n, 2))`` for points), the reward is the
sum of the robots' rewards, and ``info`` holds each robot's info under its agent name (with the
stacked ``action_mask``). Seeding is the parallel environment's (one generator,
``self.np_random``).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from mrexplore.config import Scenario
from mrexplore.env.config import EnvConfig
from mrexplore.env.parallel import ExplorationEnv
from mrexplore.world import World

GYM_ID = "mrexplore/Explore-v0"


def _stacked(space: spaces.Box, n: int) -> spaces.Box:
    return spaces.Box(np.stack([space.low] * n), np.stack([space.high] * n), dtype=space.dtype)


class ExplorationGymEnv(gymnasium.Env):
    """One robot, or a central agent for the whole team, as a Gymnasium environment.

    Args: as :class:`~mrexplore.env.parallel.ExplorationEnv`.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario | None = None, config: EnvConfig | None = None, *,
                 world: World | None = None, **settings: Any):
        self.parallel = ExplorationEnv(scenario, config, world=world, **settings)
        agents = self.parallel.possible_agents
        first = agents[0]
        self.central = len(agents) > 1
        if not self.central:
            self.observation_space = self.parallel.observation_space(first)
            self.action_space = self.parallel.action_space(first)
            return
        one = self.parallel.observation_space(first)
        self.observation_space = spaces.Dict({key: _stacked(sub, len(agents))
                                              for key, sub in one.spaces.items()})
        action = self.parallel.action_space(first)
        if isinstance(action, spaces.Discrete):
            self.action_space = spaces.MultiDiscrete([int(action.n)] * len(agents))
        else:
            self.action_space = _stacked(action, len(agents))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        observations, infos = self.parallel.reset(seed=seed, options=options)
        assert self.parallel.np_random is not None  # reset made it
        self.np_random = self.parallel.np_random  # one generator draws the episodes' seeds
        return self._obs(observations), self._info(infos)

    def step(self, action):
        agents = self.parallel.possible_agents
        actions = {a: action[i] for i, a in enumerate(agents)} if self.central else {agents[0]: action}
        observations, rewards, terminations, truncations, infos = self.parallel.step(actions)
        return (self._obs(observations), float(sum(rewards.values())), any(terminations.values()),
                any(truncations.values()), self._info(infos))

    def close(self) -> None:
        self.parallel.close()

    def _obs(self, observations: dict[str, dict[str, np.ndarray]]):
        agents = self.parallel.possible_agents
        if not self.central:
            return observations[agents[0]]
        return {key: np.stack([observations[a][key] for a in agents]) for key in observations[agents[0]]}

    def _info(self, infos: dict[str, dict[str, Any]]) -> dict[str, Any]:
        agents = self.parallel.possible_agents
        if not self.central:
            return infos[agents[0]]
        out: dict[str, Any] = dict(infos)
        if "action_mask" in infos[agents[0]]:
            out["action_mask"] = np.stack([infos[a]["action_mask"] for a in agents])
        return out


def register_envs() -> None:
    """Register :data:`GYM_ID` with Gymnasium (``gymnasium.make("mrexplore/Explore-v0", ...)``
    takes the constructor's arguments). Called by the user, not on import; a second call is a
    no-op."""
    if GYM_ID not in gymnasium.registry:
        gymnasium.register(GYM_ID, entry_point="mrexplore.env.single:ExplorationGymEnv",
                           nondeterministic=False)
