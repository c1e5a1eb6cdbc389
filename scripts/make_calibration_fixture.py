#!/usr/bin/env python3
"""Copy the CEINMS-RT LowerLimbModel trials that the calibration tests use into test/data/ceinms/,
and compute their geometry (L^MT, moment arms) with OpenSim (muscle_ros.calibration.opensim_geometry).

    python scripts/make_calibration_fixture.py [SOURCE]   # SOURCE: ../shared/data/ceinms-lowerlimb

Copied unchanged: data/<trial>/emgFilt.sto, id.sto, ik.sto and data/subjectCalibrated.xml; made
here: data/<trial>/geometry.npz (the 11 muscles of the CEINMS-RT map about ankle_angle_r and
knee_angle_r). See test/data/ceinms/PROVENANCE.md.
"""
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from muscle_ros.calibration import opensim_geometry  # noqa: E402
from muscle_ros.calibration.ceinms import CEINMS_MUSCLES, DOFS  # noqa: E402

TRIALS = ("walk36", "walk45")
FILES = ("emgFilt.sto", "id.sto", "ik.sto")


def main() -> int:
    source = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "data" / "ceinms-lowerlimb"
    out = ROOT / "test" / "data" / "ceinms"
    for name in ("LICENSE", "model/gait2392.osim", "data/subjectCalibrated.xml"):
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source / name, out / name)
    for trial in TRIALS:
        (out / "data" / trial).mkdir(parents=True, exist_ok=True)
        for f in FILES:
            shutil.copyfile(source / "data" / trial / f, out / "data" / trial / f)
        opensim_geometry.cached(out / "model/gait2392.osim", out / "data" / trial / "ik.sto", CEINMS_MUSCLES, DOFS,
                                out / "data" / trial / "geometry.npz")
        print(f"{trial}: done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
