"""package.xml and the colcon instructions install what setup.py requires: each library either has a
rosdep key that package.xml declares, or is in the pip line of the workspace instructions (README and
docs/installation.md); and package.xml names only rosdep keys that exist.

The keys that exist are those of ros/rosdistro's rosdep/python.yaml (snapshot of 2026-08): a key
that it lacks makes `rosdep install` stop with "Cannot locate rosdep definition"."""

import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ROSDEP_PYTHON_KEYS = {  # the python3-* keys of rosdep/python.yaml this package could use
    "python3-numpy": "numpy",
    "python3-yaml": "pyyaml",
    "python3-scipy": "scipy",
    "python3-numba": "numba",
    "python3-pytest": "pytest",
    "python3-hypothesis": "hypothesis",
}
NOT_LIBRARIES = {"setuptools"}  # ROS provides it to every ament_python package


def _package_keys(kind: str) -> set:
    root = ET.parse(ROOT / "package.xml").getroot()
    return {e.text.strip() for e in root.iter(kind)}


def _install_requires() -> set:
    """setup.py's install_requires, names only, without the ROS wheels (ROS itself provides those)."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "install_requires":
            names = {re.split(r"[<>=\[ ]", e.value)[0] for e in node.value.elts if isinstance(e, ast.Constant)}
            return names - NOT_LIBRARIES
    raise AssertionError("setup.py has no install_requires")


def _pip_line(path: Path) -> set:
    """The libraries of the `pip install` line that follows `rosdep install` in a file's instructions."""
    lines = path.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("rosdep install"))
    line = lines[at + 1].split("#")[0].split()
    assert line[:2] == ["pip", "install"], lines[at + 1]
    return set(line[2:])


def test_package_xml_names_only_rosdep_keys_that_exist():
    python_keys = {k for k in _package_keys("exec_depend") | _package_keys("test_depend") if k.startswith("python3-")}
    assert python_keys <= set(ROSDEP_PYTHON_KEYS), python_keys - set(ROSDEP_PYTHON_KEYS)


def test_every_required_library_is_a_rosdep_key_or_in_the_pip_line():
    by_rosdep = {ROSDEP_PYTHON_KEYS[k] for k in _package_keys("exec_depend") if k in ROSDEP_PYTHON_KEYS}
    for path in (ROOT / "README.md", ROOT / "docs" / "installation.md"):
        pip = _pip_line(path)
        assert _install_requires() - by_rosdep - pip == set(), path
        assert pip & by_rosdep == set(), f"{path}: pip installs what rosdep does"
