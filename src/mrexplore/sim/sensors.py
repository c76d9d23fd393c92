"""The sensor protocol: what the simulator asks of a robot's range sensor.

A sensor turns the true pose into a :class:`Scan` from the ground truth; the robot's mapper
integrates it. The lidar (:mod:`mrexplore.sim.lidar`) is one implementation; ``sim.sensor`` names
the one a run uses, from :data:`SENSORS`. A new sensor is a class with a ``scan`` method and one
entry there (see ``docs/extending.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from mrexplore.config import Scenario
from mrexplore.errors import InputError
from mrexplore.grid import Pose
from mrexplore.params import did_you_mean
from mrexplore.sim.lidar import Lidar
from mrexplore.sim.raycast import RayCaster
from mrexplore.sim.scan import Scan


class Sensor(Protocol):
    """A range sensor on one robot."""

    def scan(self, pose: Pose, rng: np.random.Generator, discs: np.ndarray | None = None) -> Scan:
        """Scan the truth from the robot's true ``pose``; draw noise from ``rng`` only.

        ``discs``: float64 (k, 3) the other robots ``(x, y, radius)`` [m], which a sensor that sees
        robots (as Gazebo's laser does) must see too; None for none.
        """


SensorFactory = Callable[[Scenario, RayCaster], Sensor]


def _lidar(scenario: Scenario, caster: RayCaster) -> Sensor:
    return Lidar(scenario.lidar, caster)


# sim.sensor value -> factory(scenario, caster of the truth)
SENSORS: dict[str, SensorFactory] = {"lidar": _lidar}


def make_sensor(scenario: Scenario, caster: RayCaster) -> Sensor:
    """The sensor ``scenario.sim.sensor`` names (InputError for an unknown name)."""
    name = scenario.sim.sensor
    try:
        factory = SENSORS[name]
    except KeyError:
        raise InputError(f"unknown sensor 'sim.sensor={name}'{did_you_mean(name, SENSORS)}; "
                         f"known: {', '.join(SENSORS)}") from None
    return factory(scenario, caster)
