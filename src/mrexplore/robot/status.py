"""Goal statuses as move_base reports them to an action client (actionlib GoalStatus names)."""

from __future__ import annotations

from enum import Enum


class GoalStatus(str, Enum):
    """Navigation status of a robot's current goal (actionlib GoalStatus names)."""

    NONE = "NONE"  # no goal was ever sent, or it was cancelled
    PENDING = "PENDING"  # received, not yet planned
    ACTIVE = "ACTIVE"  # a path exists and the robot follows it
    SUCCEEDED = "SUCCEEDED"  # the robot came within the goal tolerance
    ABORTED = "ABORTED"  # no plan, or no progress
