"""numba's on-disk cache never serves a function compiled from another version of the package: a
change of one module (here a curve) reaches the compiled functions of the other modules that
inline it (here the elastic tendon's outputs), although their own source files are unchanged."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import muscle_ros

PACKAGE = Path(muscle_ros.__file__).resolve().parent
# elastic.outputs' tendon force for a stretched tendon (model 3a; the linear tendon of Anderson 2007)
PROBE = """
from muscle_ros.core import elastic, params, rows
muscle = {"model": "3a", "max_isometric_force": 1000.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2}
q = rows.parameter_rows([params.validate_muscle("m", muscle)])[0]
print(repr(elastic.outputs(0.1, 0.31, q)[0]))
"""
LINEAR_TENDON = "return strain / q[E0], 1.0 / q[E0]"


def _tendon_force(root: Path) -> float:
    env = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}  # the in-tree cache
    env["PYTHONPATH"] = str(root)
    run = subprocess.run(
        ["timeout", "-k", "5", "300", sys.executable, "-c", PROBE],
        env=env,
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(run.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_a_changed_module_reaches_the_cached_functions_of_another(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "muscle_ros", ignore=shutil.ignore_patterns("__pycache__"))
    before = _tendon_force(tmp_path)
    assert any((tmp_path / "muscle_ros" / "core" / "__pycache__").glob("elastic.outputs-*.nbi"))  # cached
    assert _tendon_force(tmp_path) == before  # and loaded: the same package gives the same result
    curve = tmp_path / "muscle_ros" / "core" / "anderson2007.py"
    source = curve.read_text()
    assert LINEAR_TENDON in source
    curve.write_text(source.replace(LINEAR_TENDON, "return 2.0 * strain / q[E0], 2.0 / q[E0]"))
    assert _tendon_force(tmp_path) == pytest.approx(2.0 * before, rel=1e-12)  # elastic.py is unchanged
