#!/usr/bin/env python3
"""Writes the small synthetic C3D and TRC files of tests/data/io/ (valid, some odd) and
tests/data/malformed/ (each broken in one way). Nothing here comes from real recordings: the
points move on straight lines. Run from anywhere: python3 tests/data/make_marker_files.py
The expected errors (with their byte offsets and lines) are in tests/test_malformed_corpus.cpp.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
IO = os.path.join(HERE, "io")
BAD = os.path.join(HERE, "malformed")

INTEL, DEC, MIPS = 84, 85, 86


def u16(proc, v):
    return struct.pack(">H" if proc == MIPS else "<H", v & 0xFFFF)


def i16(proc, v):
    return struct.pack(">h" if proc == MIPS else "<h", v)


def f32(proc, v):
    if proc == INTEL:
        return struct.pack("<f", v)
    if proc == MIPS:
        return struct.pack(">f", v)
    # DEC/VAX F-float: the IEEE bits of 4*v with the 16-bit halves swapped.
    if v == 0:
        return b"\0\0\0\0"
    b = struct.pack("<f", v * 4.0)
    return bytes([b[2], b[3], b[0], b[1]])


def record(name, signed_id, body, last=False, locked=False, offset=None):
    n = len(name)
    out = struct.pack("b", -n if locked else n) + struct.pack("b", signed_id) + name.encode()
    off = 0 if last else 2 + len(body)
    if offset is not None:
        off = offset
    return out, off, body


def group(name, gid, desc=""):
    return (name, -gid, bytes([len(desc)]) + desc.encode())


def param(proc, name, gid, kind, values, dims=None, desc=""):
    if kind == "int":
        data = b"".join(i16(proc, v) for v in values)
        t = 2
    elif kind == "float":
        data = b"".join(f32(proc, v) for v in values)
        t = 4
    elif kind == "byte":
        data = bytes(values)
        t = 1
    else:  # strings
        length = max([len(s) for s in values] + [1])
        data = b"".join(s.ljust(length).encode() for s in values)
        t = -1
        dims = [length, len(values)] if dims is None else dims
    if dims is None:
        dims = [] if len(values) == 1 else [len(values)]
    body = struct.pack("b", t) + bytes([len(dims)]) + bytes(dims) + data + bytes([len(desc)]) + desc.encode()
    return (name, gid, body)


def param_section(proc, entries, offsets=None):
    """entries: (name, signed id, body). offsets: {index: int16 offset} overrides."""
    out = bytearray([1, 0x50, 0, proc])
    for k, (name, sid, body) in enumerate(entries):
        last = k == len(entries) - 1
        off = 0 if last else 2 + len(body)
        if offsets and k in offsets:
            off = offsets[k]
        out += struct.pack("b", len(name)) + struct.pack("b", sid) + name.encode()
        out += i16(proc, off)
        out += body
    blocks = (len(out) + 511) // 512
    out += b"\0" * (blocks * 512 - len(out))
    out[2] = blocks
    return bytes(out)


def position(f, j):
    return (10.0 * j + 0.5 * f, 20.0 * j - 0.25 * f, 100.0 + j)


def c3d(proc=INTEL, storage="float", labels=("A", "B"), frames=4, first=1, rate=100.0, units="mm",
        analog_channels=0, missing=((1, 0),), extra=(), point_group="POINT", header_points=None,
        param_data_start=None, offsets=None, skip_params=False, header_first=None, header_last=None):
    scale = 0.01 if storage == "int" else -0.01
    n = len(labels)
    analog_per_frame = analog_channels  # one sample per channel per frame
    pid = 1
    entries = []
    if not skip_params:
        entries.append(group(point_group, pid, "3D points"))
        entries.append(param(proc, "USED", pid, "int", [n]))
        entries.append(param(proc, "SCALE", pid, "float", [scale]))
        entries.append(param(proc, "RATE", pid, "float", [rate]))
        entries.append(param(proc, "DATA_START", pid, "int", [0]))
        entries.append(param(proc, "FRAMES", pid, "int", [frames]))
        if units is not None:
            entries.append(param(proc, "UNITS", pid, "str", [units]))
        if n:
            entries.append(param(proc, "LABELS", pid, "str", list(labels)))
        entries.append(group("ANALOG", 2, "analog"))
        entries.append(param(proc, "USED", 2, "int", [analog_channels]))
        entries.append(param(proc, "RATE", 2, "float", [rate]))
        if analog_channels:
            entries.append(param(proc, "LABELS", 2, "str", ["CH%d" % (c + 1) for c in range(analog_channels)]))
            entries.append(param(proc, "FORMAT", 2, "str", ["SIGNED"]))
        entries += list(extra)
    section = param_section(proc, entries, offsets)
    data_block = 2 + len(section) // 512
    # DATA_START's value: patch it in now that the size is known.
    if not skip_params:
        ds = param_data_start if param_data_start is not None else data_block
        k = [i for i, e in enumerate(entries) if e[0] == "DATA_START"][0]
        entries[k] = param(proc, "DATA_START", pid, "int", [ds])
        section = param_section(proc, entries, offsets)
    last = first + frames - 1
    h = bytearray(512)
    h[0], h[1] = 2, 0x50
    h[2:4] = u16(proc, n if header_points is None else header_points)
    h[4:6] = u16(proc, analog_per_frame)
    h[6:8] = u16(proc, first if header_first is None else header_first)
    h[8:10] = u16(proc, last if header_last is None else header_last)
    h[12:16] = f32(proc, scale)
    h[16:18] = u16(proc, data_block)
    h[18:20] = u16(proc, 1 if analog_channels else 0)
    h[20:24] = f32(proc, rate)
    data = bytearray()
    for f in range(frames):
        for j in range(n):
            miss = (f, j) in missing
            x, y, z = (0.0, 0.0, 0.0) if miss else position(f, j)
            word = -1 if miss else (3 << 8) | 7  # cameras 1 and 2, residual 7 * |scale|
            if storage == "float":
                data += f32(proc, x) + f32(proc, y) + f32(proc, z) + f32(proc, float(word))
            else:
                data += b"".join(i16(proc, int(round(v / scale))) for v in (x, y, z)) + i16(proc, word)
        for c in range(analog_channels):
            v = 100 * c + f
            data += f32(proc, float(v)) if storage == "float" else i16(proc, v)
    out = bytes(h) + section + bytes(data)
    out += b"\0" * ((-len(out)) % 512)
    return out


def write(folder, name, data):
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def first_record_offset_at(section_start=512):
    # The POINT group record: name length, id, "POINT", then the offset word.
    return section_start + 4 + 2 + len("POINT")


def main():
    # ---- valid C3D: one trial in six encodings, and odd-but-valid files ----
    for proc, tag in ((INTEL, "intel"), (DEC, "dec"), (MIPS, "mips")):
        for storage in ("int", "float"):
            write(IO, "markers_%s_%s.c3d" % (tag, storage), c3d(proc, storage))
    write(IO, "markers_rate_fraction.c3d", c3d(rate=59.94, first=100))
    write(IO, "markers_group_blanks.c3d",
          c3d(extra=[group("FORCE PLATFORM", 3, "a name with a blank"), param(INTEL, "USED", 3, "int", [0]),
                     param(INTEL, "LOCKED", 3, "byte", [1, 2, 3])]))
    write(IO, "markers_analog_only.c3d", c3d(labels=(), analog_channels=3, missing=()))
    # An empty parameter section: the header alone says what the data is.
    write(IO, "markers_empty_parameters.c3d", c3d(skip_params=True))

    # ---- malformed C3D ----
    good = c3d()
    b = bytearray(good)
    b[1] = 0
    write(BAD, "c3d_not_c3d.c3d", bytes(b))
    write(BAD, "c3d_truncated_header.c3d", good[:100])
    write(BAD, "c3d_truncated_parameters.c3d", good[:560])
    # Data: 4 frames x 2 points x 16 bytes from block 3 (byte 1024); cut inside frame 3.
    write(BAD, "c3d_truncated_data.c3d", good[:1024 + 2 * 32 + 5])
    b = bytearray(good)
    b[0] = 200
    write(BAD, "c3d_parameters_past_end.c3d", bytes(b))
    b = bytearray(good)
    b[515] = 90
    write(BAD, "c3d_bad_processor.c3d", bytes(b))
    write(BAD, "c3d_offset_negative.c3d", c3d(offsets={1: -6}))
    write(BAD, "c3d_offset_overlap.c3d", c3d(offsets={1: 3}))
    write(BAD, "c3d_offset_past_end.c3d", c3d(offsets={1: 30000}))
    write(BAD, "c3d_used_disagrees.c3d", c3d(header_points=3))
    write(BAD, "c3d_data_start_disagrees.c3d", c3d(param_data_start=7))
    b = bytearray(c3d(param_data_start=2))
    b[16:18] = u16(INTEL, 2)
    write(BAD, "c3d_data_overlaps_parameters.c3d", bytes(b))
    write(BAD, "c3d_bad_data_type.c3d", c3d(extra=[("ODD", 1, struct.pack("b", 3) + b"\0" + b"\0\0\0" + b"\0")]))
    write(BAD, "c3d_unknown_group.c3d", c3d(extra=[param(INTEL, "STRAY", 9, "int", [1])]))
    write(BAD, "c3d_frames_reversed.c3d", c3d(header_first=10, header_last=5))

    # ---- valid TRC ----
    names = ["A", "B", "C"]

    def trc(rows, sep="\t", first_line=None, keys=None, values=None, name_line=None, eol="\n", axes=True):
        out = [first_line or sep.join(["PathFileType", "4", "(X/Y/Z)", "tiny.trc"])]
        out.append(sep.join(keys or ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
                                     "OrigDataStartFrame", "OrigNumFrames"]))
        out.append(sep.join(values or ["100", "100", str(len(rows)), "3", "mm", "100", "1", str(len(rows))]))
        out.append(name_line or sep.join(["Frame#", "Time"] + sum([[n, "", ""] for n in names], [])))
        if axes:
            out.append(sep.join(["", ""] + sum([["X%d" % i, "Y%d" % i, "Z%d" % i] for i in (1, 2, 3)], [])))
        out.append("")
        for r in rows:
            out.append(sep.join(r))
        return eol.join(out) + eol

    def row(f, blank=(), nan=()):
        cells = [str(f), "%g" % ((f - 1) / 100.0)]
        for j in range(3):
            if j in blank:
                cells += ["", "", ""]
            elif j in nan:
                cells += ["NaN", "nan", "NAN"]
            else:
                x, y, z = position(f - 1, j)
                cells += ["%g" % x, "%g" % y, "%g" % z]
        return cells

    rows = [row(1), row(2, blank=(1,)), row(3, nan=(2,)), row(4)]
    write(IO, "markers_tabs.trc", trc(rows))
    write(IO, "markers_commas.trc", trc(rows, sep=","))
    win = "PathFileType  4\t(X/Y/Z) C:\\Users\\Some One\\My Documents\\trial 1.trc"
    erows = [[c if i < 2 or not c else "%.6e" % float(c) for i, c in enumerate(r)] for r in rows]
    write(IO, "markers_windows.trc", trc(erows, first_line=win, eol="\r\n"))
    write(IO, "markers_rate_fraction.trc",
          trc(rows, values=["29.97", "29.97", "4", "3", "m", "29.97", "7", "4"], axes=False))

    # ---- malformed TRC (lines: 1 path, 2 keys, 3 values, 4 names, 5 axes, 6 blank, 7.. rows) ----
    write(BAD, "trc_not_trc.trc", "Frame#\tTime\n1\t0\n")
    write(BAD, "trc_truncated_header.trc", trc(rows).split("\n", 2)[0] + "\n" + trc(rows).split("\n")[1] + "\n")
    write(BAD, "trc_no_rate.trc", trc(rows, keys=["Rate", "X", "NumFrames", "NumMarkers", "Units"]))
    write(BAD, "trc_bad_units.trc", trc(rows, values=["100", "100", "4", "3", "furlong", "100", "1", "4"]))
    write(BAD, "trc_nummarkers.trc", trc(rows, values=["100", "100", "4", "2", "mm", "100", "1", "4"]))
    write(BAD, "trc_no_markers.trc", trc(rows, values=["100", "100", "4", "0", "mm", "100", "1", "4"]))
    write(BAD, "trc_duplicate_key.trc",
          trc(rows, keys=["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate", "NumMarkers",
                          "OrigNumFrames"]))
    write(BAD, "trc_numframes_more.trc", trc(rows, values=["100", "100", "3", "3", "mm", "100", "1", "3"]))
    write(BAD, "trc_numframes_fewer.trc", trc(rows, values=["100", "100", "6", "3", "mm", "100", "1", "6"]))
    write(BAD, "trc_ragged.trc", trc([row(1), row(2), row(3)[:-1], row(4)]))
    bad = row(2)
    bad[3] = ""
    write(BAD, "trc_partial_marker.trc", trc([row(1), bad, row(3), row(4)]))
    bad = row(3)
    bad[4] = "1.2.3"
    write(BAD, "trc_not_a_number.trc", trc([row(1), row(2), bad, row(4)]))
    bad = row(1)
    bad[2] = "-inf"
    write(BAD, "trc_inf.trc", trc([bad, row(2), row(3), row(4)]))
    write(BAD, "trc_no_rows.trc", trc([], values=["100", "100", "0", "3", "mm", "100", "1", "0"]))
    write(BAD, "trc_name_line.trc", trc(rows, name_line="Frame\tTime\tA\t\t\tB\t\t\tC\t\t"))


if __name__ == "__main__":
    main()
