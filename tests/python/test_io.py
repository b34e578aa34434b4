"""ban.read for every format libban reads, ban.write round trips for every format it writes,
and unparsable files."""

import numpy as np
import pytest

import ban


def damaged_cm(cmu_clip):
    amc, asf = cmu_clip
    clip = ban.read(str(amc), asf=str(asf)).to_units("cm")
    return ban.corrupt(clip, "random:0.3", seed=4)


def test_reads_amc_with_its_asf(cmu_clip):
    amc, asf = cmu_clip
    m = ban.read(str(amc), asf=str(asf))
    assert m.frames == 148 and len(m.joints) == 31 and m.joints[0] == "root"
    assert m.fps == 120.0 and m.units == "file" and m.file_unit_metres == pytest.approx(0.0254 / 0.45)
    assert m.observed.all() and np.isfinite(m.positions).all()
    assert m.parents[0] == -1 and all(p >= 0 for p in m.parents[1:])
    # The ASF is found next to the clip's folder when not given (<folder>/../asf/<subject>.asf).
    np.testing.assert_array_equal(ban.read(str(amc)).positions, m.positions)
    assert ban.read(str(amc), asf=str(asf), fps=60).fps == 60.0


def test_reads_bvh_c3d_and_trc(data_dir):
    bvh = ban.read(str(data_dir / "cmu" / "bvh_samples" / "02_01.bvh"))
    assert len(bvh.joints) == 31 and bvh.fps == pytest.approx(120.0, rel=1e-3) and bvh.frames > 100
    c3d = ban.read(str(data_dir / "markers" / "samples" / "c3d" / "c3dorg_sample01__Eb015pr.c3d"))
    assert c3d.frames > 0 and len(c3d.joints) > 10 and c3d.fps > 0
    assert c3d.missing > 0  # this sample has real gaps (residual -1)
    trc = ban.read(str(data_dir / "markers" / "samples" / "trc" / "opensim__dataWithBlanksForMissingMarkers.trc"))
    assert trc.frames > 0 and trc.missing > 0
    assert np.isnan(trc.positions[~trc.observed]).all()
    assert np.isfinite(trc.positions[trc.observed]).all()


def test_bvh_end_sites(data_dir):
    path = str(data_dir / "cmu" / "bvh_samples" / "01_01.bvh")  # End Sites with real offsets
    named = ban.read(path)
    assert len(named.joints) == 38 and "LeftToeBase_end" in named.joints and "Head_end" in named.joints
    assert len(ban.read(path, end_sites="none").joints) == 31
    assert len(ban.read(path, end_sites="all").joints) == 38
    with pytest.raises(ban.ArgumentError, match="end_sites must be"):
        ban.read(path, end_sites="some")


@pytest.mark.parametrize("ext", ["csv", "trc", "c3d"])
def test_round_trip_keeps_values_and_gaps(cmu_clip, tmp_path, ext):
    damaged = damaged_cm(cmu_clip)
    assert damaged.missing > 0
    path = tmp_path / f"clip.{ext}"
    ban.write(damaged, str(path))
    back = ban.read(str(path))
    if back.units != "cm":
        back = back.to_units("cm")
    assert back.joints == damaged.joints and back.frames == damaged.frames
    assert back.fps == pytest.approx(damaged.fps)
    np.testing.assert_array_equal(back.observed, damaged.observed)
    assert np.isnan(back.positions[~back.observed]).all()
    if ext == "c3d":  # float32 storage
        np.testing.assert_allclose(back.positions, damaged.positions, rtol=1e-6, atol=1e-4)
    else:  # written with enough digits to read back bit for bit
        np.testing.assert_array_equal(back.positions, damaged.positions)


def test_write_refuses_unknown_extensions(cmu_clip, tmp_path):
    with pytest.raises(ban.ArgumentError):
        ban.write(damaged_cm(cmu_clip), str(tmp_path / "clip.xyz"))
    assert not (tmp_path / "clip.xyz").exists()


@pytest.mark.parametrize("name, text, line", [
    ("bad.csv", "frame,a_x,a_y,a_z\n0,1,2,3\n1,1,oops,3\n", 3),
    ("bad.bvh", "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0\n", 4),
    ("bad.trc", "PathFileType\t4\t(X/Y/Z)\tx.trc\nnot a header\n", None),
])
def test_unparsable_files_are_parse_errors_with_file_and_line(tmp_path, name, text, line):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ban.ParseError) as e:
        ban.read(str(path))
    assert e.value.file == str(path)
    if line is not None:
        assert e.value.line == line
    assert str(path) in str(e.value)


def test_garbage_c3d_and_amc(tmp_path, cmu_clip):
    c3d = tmp_path / "bad.c3d"
    c3d.write_bytes(b"\x02\x50" + b"\xff" * 100)
    with pytest.raises((ban.ParseError, ban.LimitError)):
        ban.read(str(c3d))
    amc = tmp_path / "09_99.amc"
    amc.write_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 4 5\n")
    with pytest.raises(ban.Error) as e:
        ban.read(str(amc), asf=str(cmu_clip[1]))
    assert e.value.file == str(amc)


def test_missing_files_and_unknown_types(tmp_path):
    with pytest.raises(ban.IoError):
        ban.read(str(tmp_path / "absent.csv"))
    with pytest.raises(ban.ArgumentError):
        ban.read(str(tmp_path / "clip.xyz"))
    with pytest.raises(ban.IoError, match="no skeleton"):
        (tmp_path / "07_01.amc").write_text(":FULLY-SPECIFIED\n")
        ban.read(str(tmp_path / "07_01.amc"))
    with pytest.raises(ban.ArgumentError, match="fps"):
        ban.read(str(tmp_path / "absent.csv"), fps=float("nan"))
