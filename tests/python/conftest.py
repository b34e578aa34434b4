"""Fixtures for the ban Python tests: real clips from BAN_DATA_DIR (read-only: every file the
tests write goes to pytest's tmp_path) and the `ban` command to compare against.

ctest sets PYTHONPATH=<build>/python, BAN_CLI, BAN_DATA_DIR and BAN_EXPECTED_VERSION."""

import os
import pathlib

import pytest


def _data_dir():
    d = pathlib.Path(os.environ.get("BAN_DATA_DIR", "/work/shared/data"))
    if not (d / "cmu" / "manifest.tsv").is_file():
        pytest.fail(f"no real data at {d}: set BAN_DATA_DIR to the folder holding cmu/manifest.tsv")
    return d


@pytest.fixture(scope="session")
def data_dir():
    return _data_dir()


@pytest.fixture(scope="session")
def cmu_clip(data_dir):
    """The first running clip of cmu/manifest.tsv (09_01: 148 frames, 31 joints) and its ASF."""
    root = data_dir / "cmu"
    with open(root / "manifest.tsv") as f:
        header = f.readline().rstrip("\n").split("\t")
        for line in f:
            row = dict(zip(header, line.rstrip("\n").split("\t")))
            if row["format"] == "amc" and row["activity"] == "running":
                return root / row["path"], root / row["skeleton"]
    pytest.fail("manifest.tsv lists no running AMC clip")


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("BAN_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("BAN_CLI must name the built `ban` command (ctest sets it)")
    return path
