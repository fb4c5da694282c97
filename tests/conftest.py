"""Test configuration: hypothesis profiles and the path to the reference observer.

Profiles (choose with ``HYPOTHESIS_PROFILE=<name>``; ``ci`` is the default):

* ``ci``: enough examples to find the usual edge cases (the whole suite takes
  about two minutes on two cores);
* ``dev``: a quick smoke run while editing;
* ``thorough``: many examples, for a nightly or a pre-release run.

``deadline=None`` everywhere: the O(N w h) reference is slow on purpose, so
per-example timing is noise, not a signal.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).resolve().parent))  # ``import reference``

_common = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
# CI (CI=true) runs a fixed sequence of examples, so a submission cannot turn red by
# the luck of the draw; everywhere else each run explores new examples.
settings.register_profile("ci", max_examples=200, derandomize=bool(os.environ.get("CI")), **_common)
settings.register_profile("dev", max_examples=15, **_common)
settings.register_profile("thorough", max_examples=1000, **_common)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# Whatever ROS 2 process a test starts (the docs' `simulate --ros2` commands included) stays on
# the loopback interface, in a domain of this worker's own, which another test session on the
# same machine is unlikely to share (its workers have another parent); tests/test_node.py's
# ros_env gives each of its tests a domain of its own below 90.
_WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:] or 0)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_DOMAIN_ID"] = str(100 + (2 * os.getppid() + _WORKER) % 120)  # Fast DDS: <= 232
os.environ.pop("ROS_STATIC_PEERS", None)


def pytest_configure(config: pytest.Config) -> None:
    """Where ``../shared`` must be here (CI, ``.ci/run``), its absence stops the run at once:
    otherwise every test of the shared logs would skip and the run would look green."""
    from bag_helpers import REALDATA, REQUIRE_SHARED

    if REQUIRE_SHARED and not REALDATA.is_dir():
        raise pytest.UsageError(f"VIBTOOL_REQUIRE_SHARED is set but {REALDATA} is not there")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Run the property-based tests first.

    They are the longest; started last, one of them would leave the other
    worker idle while it finishes. The order of the others is kept.
    """
    items.sort(
        key=lambda item: not getattr(getattr(item, "obj", None), "is_hypothesis_test", False)
    )


@pytest.fixture(scope="session")
def hostile():
    """A :class:`hostile.Worker` that runs cases under a memory and time bound."""
    from hostile import Worker

    worker = Worker()
    yield worker
    worker.close()
    _HOSTILE_RUNS[0] += worker.runs


# Hostile cases run in this process, and (on the controller) by the xdist workers: the
# fuzz profile's case count, printed at the end of the run.
_HOSTILE_RUNS = [0]


def pytest_sessionfinish(session: pytest.Session) -> None:
    if hasattr(session.config, "workeroutput"):  # an xdist worker: report to the controller
        session.config.workeroutput["hostile_runs"] = _HOSTILE_RUNS[0]


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error) -> None:
    _HOSTILE_RUNS[0] += getattr(node, "workeroutput", {}).get("hostile_runs", 0)


def pytest_terminal_summary(terminalreporter) -> None:
    if _HOSTILE_RUNS[0]:
        profile = os.environ.get("VIBTOOL_FUZZ") or "ci"
        terminalreporter.write_line(f"hostile cases run: {_HOSTILE_RUNS[0]} ({profile} profile)")
