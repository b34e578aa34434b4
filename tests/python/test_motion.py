"""ban.Motion and the NaN convention."""

import copy
import math
import subprocess
import sys

import numpy as np
import pytest

import ban


def grid(frames=5, joints=2):
    return np.arange(frames * joints * 3, dtype=np.float64).reshape(frames, joints, 3)


def test_version_is_the_library_version():
    import os
    expected = os.environ.get("BAN_EXPECTED_VERSION")
    assert expected, "ctest sets BAN_EXPECTED_VERSION to the project version"
    assert ban.__version__ == expected


LIBTORCH_PROBE = """
import sys
import numpy as np
import ban

def torch_loaded():
    with open("/proc/self/maps") as f:
        return any("libtorch" in line or "libc10" in line for line in f)

print(torch_loaded())
p = np.random.default_rng(1).normal(size=(60, 31, 3))
p[10:20, 3] = np.nan
names = ban.read(sys.argv[1], asf=sys.argv[2]).joints
m = ban.Motion(p, names, 120.0)
for method in ["linear", "spline", "sr-l1", "pca", "lrmc"]:
    ban.recover(m, method=method)
ban.score(m, ban.recover(m, method="linear").motion, ban.corrupt(m, "long-gap:0.1", seed=1))
print(torch_loaded())
try:
    r = ban.recover(m, method="ban")
    print(torch_loaded(), r.motion.missing)
except ban.IoError as e:
    print("IoError", e)
"""


def _probe(cmu_clip, **env):
    import os
    out = subprocess.run([sys.executable, "-c", LIBTORCH_PROBE, str(cmu_clip[0]), str(cmu_clip[1])],
                         capture_output=True, text=True, env={**os.environ, **env})
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()


def test_import_and_classical_fills_do_not_load_libtorch(cmu_clip):
    # Only a network method loads libban's network backend, and with it LibTorch.
    assert _probe(cmu_clip) == ["False", "False", "True 0"]


def test_without_the_network_backend_classical_fills_work_and_networks_say_why(cmu_clip, tmp_path):
    missing = str(tmp_path / "no-backend.so")
    lines = _probe(cmu_clip, BAN_BACKEND=missing)
    assert lines[:2] == ["False", "False"]
    assert lines[2].startswith("IoError") and missing in lines[2], lines[2]


def test_nan_marks_a_missing_sample():
    p = grid()
    p[1, 0] = np.nan
    p[3, 1] = np.nan
    m = ban.Motion(p, ["a", "b"], 30.0)
    assert m.frames == 5 and len(m) == 5 and m.joints == ["a", "b"] and m.fps == 30.0 and m.units == "cm"
    assert m.observed.dtype == np.bool_ and m.observed.shape == (5, 2)
    assert not m.observed[1, 0] and not m.observed[3, 1] and m.observed.sum() == 8
    assert m.missing == 2
    assert np.isnan(m.positions[1, 0]).all()
    np.testing.assert_array_equal(m.positions, p)  # NaN compares equal in assert_array_equal


def test_views_are_read_only_and_not_copies():
    m = ban.Motion(grid(), ["a", "b"], 30.0)
    a, b = m.positions, m.positions
    assert a.dtype == np.float64 and a.shape == (5, 2, 3)
    assert np.shares_memory(a, b)  # both views of the Motion's own storage
    assert not a.flags.writeable and not m.observed.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1.0
    del m  # the view keeps the storage alive
    assert a[4, 1, 2] == 29.0


def test_part_nan_or_infinite_samples_are_refused():
    p = grid()
    p[2, 1, 0] = np.nan
    with pytest.raises(ban.DataError, match=r"frame 2, joint 'b' has 1 NaN"):
        ban.Motion(p, ["a", "b"], 30.0)
    p = grid()
    p[0, 0, 2] = np.inf
    with pytest.raises(ban.DataError, match="infinite"):
        ban.Motion(p, ["a", "b"], 30.0)


@pytest.mark.parametrize("bad", [
    np.zeros((5, 2), dtype=np.float64),
    np.zeros((5, 2, 2), dtype=np.float64),
    np.zeros((5, 2, 3, 1), dtype=np.float64),
])
def test_wrong_shapes_are_argument_errors(bad):
    with pytest.raises(ban.ArgumentError, match=r"shape \[frames, joints, 3\]"):
        ban.Motion(bad, ["a", "b"], 30.0)


@pytest.mark.parametrize("dtype", [np.float32, np.int64, np.int32, object])
def test_wrong_dtypes_are_argument_errors(dtype):
    with pytest.raises(ban.ArgumentError, match="float64"):
        ban.Motion(grid().astype(dtype), ["a", "b"], 30.0)


def test_non_contiguous_arrays_are_accepted():
    p = np.asfortranarray(grid())
    m = ban.Motion(p[:, ::-1, :], ["a", "b"], 30.0)
    np.testing.assert_array_equal(m.positions, p[:, ::-1, :])


@pytest.mark.parametrize("fps", [float("nan"), 0.0, -30.0, float("inf"), "fast", None])
def test_bad_fps_is_an_argument_error(fps):
    with pytest.raises(ban.ArgumentError, match="fps"):
        ban.Motion(grid(), ["a", "b"], fps)


def test_mismatched_or_bad_joint_lists():
    with pytest.raises(ban.ArgumentError, match="2 joints but 3 joint names"):
        ban.Motion(grid(), ["a", "b", "c"], 30.0)
    with pytest.raises(ban.ArgumentError):
        ban.Motion(grid(), ["a", "a"], 30.0)  # repeated name
    with pytest.raises(ban.ArgumentError):
        ban.Motion(grid(), ["a", ""], 30.0)
    with pytest.raises(ban.ArgumentError, match="sequence of names"):
        ban.Motion(grid(), "ab", 30.0)
    with pytest.raises(ban.ArgumentError, match="must be str"):
        ban.Motion(grid(), ["a", 2], 30.0)
    with pytest.raises(ban.ArgumentError, match="3 parents for 2 joints"):
        ban.Motion(grid(), ["a", "b"], 30.0, parents=[-1, 0, 1])
    with pytest.raises(ban.ArgumentError):
        ban.Motion(grid(), ["a", "b"], 30.0, parents=[1, -1])  # child before parent
    with pytest.raises(ban.ArgumentError, match="unit"):
        ban.Motion(grid(), ["a", "b"], 30.0, units="furlong")
    with pytest.raises(ban.DataError, match="no joints"):
        ban.Motion(np.zeros((3, 0, 3)), [], 30.0)


def test_errors_mirror_the_error_kinds():
    for name in ["ParseError", "SkeletonError", "ArgumentError", "IoError", "CheckpointError", "LimitError",
                 "DataError", "InternalError"]:
        assert issubclass(getattr(ban, name), ban.Error)
    assert issubclass(ban.Error, Exception)
    assert issubclass(ban.ArgumentError, ValueError)
    with pytest.raises(ban.Error) as e:
        ban.Motion(grid(), ["a"], 30.0)
    assert e.value.kind == "argument" and e.value.file is None and e.value.line is None
    assert "joint names" in e.value.message


def test_parents_units_and_copies():
    m = ban.Motion(grid(), ["a", "b"], 30.0, units="m", parents=[-1, 0], first_frame=7)
    assert m.parents == [-1, 0] and m.first_frame == 7
    cm = m.to_units("cm")
    assert cm.units == "cm"
    np.testing.assert_allclose(cm.positions, grid() * 100.0)
    c = copy.deepcopy(m)
    assert c is not m and not np.shares_memory(c.positions, m.positions)
    assert "5 frames x 2 joints" in repr(m)
    assert math.isclose(m.fps, 30.0)
