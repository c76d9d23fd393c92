"""Goal statuses as move_base reports them to an action client (actionlib GoalStatus names)."""

from __future__ import annotations

from enum import Enum


class GoalStatus(str, Enum):
    """Navigation status of a robot's current goal (actionlib GoalStatus names)."""

    NONE = "NONE"  # no goal was ever sent, or it was cancelled
    PENDING = "PENDING"  # received, not yet planned
    ACTIVE = "ACTIVE"  # taken by navigation: planning or following a plan
    SUCCEEDED = "SUCCEEDED"  # the robot came within the goal tolerance
    ABORTED = "ABORTED"  # no plan within planner_patience, no valid command within controller_patience,
    # or oscillation (no oscillation_distance moved in oscillation_timeout); recoveries are off
    PREEMPTED = "PREEMPTED"  # replaced by a new goal or cancelled while PENDING / ACTIVE (the old
    # goal's final status, kept in Navigator.results; the strategy sees the new goal's status)
