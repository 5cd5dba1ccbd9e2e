"""Fixtures of the orpose module tests: a small simulated dataset and `orpose run` on it,
made once per session in a temporary folder with the CLI of the same build."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("ORPOSE_BUILD_DIR", os.path.join(ROOT, "build"))
CLI = os.path.join(BUILD, "bin", "orpose")
sys.path.insert(0, os.path.join(BUILD, "python"))


def orpose_cli(*args):
    """Runs the CLI from the repository root; returns its stdout, fails the test on error."""
    completed = subprocess.run([CLI, *args], cwd=ROOT, capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


@pytest.fixture(scope="session")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("orpose_python")


@pytest.fixture(scope="session")
def dataset_path(workdir):
    """The built-in motion every 10th frame: 24 frames, 4 views, totalcapture16."""
    path = workdir / "builtin_small.h5"
    orpose_cli("synth", "--config", "configs/sim/builtin.yaml", "--out", str(path),
               "--set", "motion.subsample=10")
    return path


def run_cli(workdir, dataset_path, config, name, *overrides):
    out = workdir / name
    args = ["run", "--config", config, "--data", str(dataset_path), "--out", str(out)]
    for override in overrides:
        args += ["--set", override]
    orpose_cli(*args)
    return out


@pytest.fixture(scope="session")
def demo_run(workdir, dataset_path):
    """`orpose run` of configs/experiments/demo.yaml (triangulate → orpsm, no fusion)."""
    return run_cli(workdir, dataset_path, "configs/experiments/demo.yaml", "demo")
