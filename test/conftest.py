import os
import sys

import pytest

# Tests import the package from the source tree and the test helpers from this folder.
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.dirname(HERE)]

# `import opensim` (at collection, by the OpenSim tests) replaces LD_LIBRARY_PATH with its own
# folder; child processes (the node under test) then cannot load the rclpy wheels' libraries.
_LIBRARY_PATH = os.environ.get("LD_LIBRARY_PATH")


@pytest.fixture(autouse=True)
def _ros_library_path():
    if _LIBRARY_PATH is not None:
        os.environ["LD_LIBRARY_PATH"] = _LIBRARY_PATH
    yield


@pytest.fixture
def ros(tmp_path):
    """One test's ROS world (ros_harness.RosTest): its own domain; every process it started ended."""
    from ros_harness import RosTest

    world = RosTest(tmp_path)
    yield world
    world.close()
