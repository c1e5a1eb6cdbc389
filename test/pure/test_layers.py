"""The package's import structure, read from its source with `ast`: every module imports, each
module's imports point down the layers of the package layout, no import cycle (lazy imports inside
functions count), no private name imported from another module, no ROS below nodes/ and tools/."""

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "muscle_ros"
# Each folder's layer: a module may import its own folder and the layers below its own. bag/ is
# MCAP and rosbag2 I/O only: it imports nothing else of the package but jit (how the package
# compiles), and the layers from calibration/distributed up may use it.
LAYERS = {
    "jit": 0,
    "times": 0,
    "core": 0,
    "geometry": 0,
    "emg": 0,
    "tracking": 0,
    "opensim_reference": 0,
    "bag": 1,
    "distributed": 2,
    "calibration": 3,
    "runtime": 4,
    "nodes": 5,
    "tools": 5,
}
# numbers only: they import only each other
PURE = {"jit", "times", "core", "geometry", "emg", "tracking", "opensim_reference"}
NO_ROS = PURE | {"distributed", "calibration", "runtime"}  # no rclpy nor ROS messages, not even through bag/
ROS_PACKAGES = {"rclpy", "rosidl_runtime_py", "builtin_interfaces", "std_msgs", "sensor_msgs", "diagnostic_msgs"}
ROS_PACKAGES |= {"rcl_interfaces", "rosgraph_msgs", "lifecycle_msgs", "std_srvs", "ament_index_python"}

PENDING: list = []  # known cases allowed until a change lands elsewhere (none)


def _pending(kind):
    return {case[1:] for case in PENDING if case[0] == kind}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str):
    """(imported module, imported names) of every import statement of a module, lazy ones too."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield (sub, ()) if sub in MODULES else (base, (alias.name,))


def _graph():
    """{module: {imported module of the package: names}} and {module: external top-level packages}."""
    inner, outer = {}, {}
    for name in MODULES:
        inner[name], outer[name] = {}, set()
        for target, names in _imports(name):
            if target.split(".")[0] == "muscle_ros":
                inner[name].setdefault(target, set()).update(names)
            else:
                outer[name].add(target.split(".")[0])
    return inner, outer


INNER, OUTER = _graph()


def _layer(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("name", sorted(MODULES))
def test_every_module_imports(name):
    importlib.import_module(name)


def test_every_folder_has_a_layer():
    assert {_layer(n) for n in MODULES} - {""} <= set(LAYERS)


def test_imports_point_down_the_layers():
    wrong = set()
    for name, targets in INNER.items():
        here = _layer(name)
        for target in targets:
            there = _layer(target)
            if there in ("", here):  # the package's empty __init__, or the same folder
                continue
            allowed = there in PURE if here in PURE else LAYERS[there] < LAYERS[here]
            if (here == "bag" and there != "jit") or not allowed:
                wrong.add((name, target))
    assert wrong - _pending("layer") == set()


def _cycles():
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in INNER.get(v, ()):
            if w not in MODULES:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(component)

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycles():
    assert [c for c in _cycles() if (frozenset(c),) not in _pending("cycle")] == []


def test_no_private_name_is_imported_from_another_module():
    private = {
        (name, target, n)
        for name, targets in INNER.items()
        for target, names in targets.items()
        for n in names
        if n.startswith("_") and not n.startswith("__")
    }
    assert private - _pending("private") == set()


def test_no_ros_below_the_nodes_and_tools():
    def reaches_ros(name, seen):
        if OUTER[name] & ROS_PACKAGES:
            return True
        seen.add(name)
        return any(reaches_ros(t, seen) for t in INNER[name] if t in MODULES and t not in seen)

    with_ros = {n for n in MODULES if _layer(n) in NO_ROS and reaches_ros(n, set())}
    assert {(n,) for n in with_ros} - _pending("ros") == set()
