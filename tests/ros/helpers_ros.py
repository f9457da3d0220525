"""Shared bits of the ROS integration tests (imported by the test modules)."""

import os

from vehicle_sim.testing import STATE_TOPICS  # noqa: F401  (re-exported for the test modules)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(REPO, "scenarios")


def full(ns, key):
    return key if key.startswith("/") else f"{ns}/{key}"


def scenario(name):
    return os.path.join(SCENARIOS, f"{name}.yaml")
