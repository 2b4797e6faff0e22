"""Shared fixtures: the paper preset and its robot."""

from __future__ import annotations

import pytest

from samen_viz.config import RobotParams, Scenario, preset


@pytest.fixture
def scenario() -> Scenario:
    """The paper preset scenario."""
    return preset("paper")


@pytest.fixture
def robot() -> RobotParams:
    """The paper preset robot."""
    return preset("paper").robot
