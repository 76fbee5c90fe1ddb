"""Packaging-level behaviour: light import, the CLI, the error hierarchy."""

import subprocess
import sys

import pytest

import labkit
from labkit import errors


def test_import_labkit_stays_light():
    code = ("import sys, labkit, labkit.kinematics, labkit.robots; "
            "print(' '.join(m for m in ('torch', 'matplotlib', 'meshcat', 'control', 'sklearn', "
            "'nbformat', 'nbclient') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import labkit pulled in: {out.stdout}"


def test_cli_version_and_help():
    v = subprocess.run([sys.executable, "-m", "labkit", "--version"], capture_output=True, text=True)
    assert v.returncode == 0 and labkit.__version__ in v.stdout
    h = subprocess.run([sys.executable, "-m", "labkit", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "demo" in h.stdout


def test_demo_runs_and_reports_verified_results():
    out = subprocess.run([sys.executable, "-m", "labkit", "demo"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    for robot in ("Desktop 3-DOF arm", "Panda", "Parallel SCARA"):
        assert robot in text
    assert "FAILED" not in text and "refused" in text


@pytest.mark.parametrize("cls, base", [
    (errors.UnreachableError, ValueError), (errors.JointLimitError, ValueError),
    (errors.InputError, ValueError), (errors.CalibrationError, ValueError),
    (errors.HardwareError, RuntimeError),
])
def test_error_hierarchy(cls, base):
    assert issubclass(cls, errors.LabkitError) and issubclass(cls, base)
