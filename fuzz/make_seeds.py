#!/usr/bin/env python3
"""Writes the fuzz seed corpora into fuzz/seeds/{c3d,text,gltf,osim,markerset,session,analyze}
from the test data.

C3D seeds: walking2 (Intel, DEC, MIPS) cut to a few frames by editing the header's last-frame
word (byte 8), POINT:FRAMES and TRIAL:ACTUAL_END_FIELD, plus tiny synthetic files (integer and
float storage, analog, force plates of types 1-4, header and EVENT-group events).
Text seeds: the first byte picks the extension in fuzz_targets/text.rs (0 .trc, 1 .mot, 2 .bvh),
the rest is the head of a real file.

glTF seeds: small skinned animations (JSON with a data: URI, and GLB with a binary chunk) that
use every path of the reader: translation, rotation (float, normalized short and byte) and scale
channels, LINEAR, STEP and CUBICSPLINE samplers, a matrix node, an interleaved bufferView.
.osim seeds: Gait2354 (subject01_simbody.osim) cut to its pelvis and right leg, in the 4.x layout,
and a 3.x-layout model. Marker sets: the presets of assets/markersets. Sessions: two documents.
analyze seeds: inputs of fuzz_targets/analyze.rs (frame count, first frame, options, edits).

Run from anywhere: python3 fuzz/make_seeds.py
"""
import base64
import json
import os
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data")
OUT = os.path.join(ROOT, "fuzz", "seeds")
# Seeds cut from files that are not committed (see runtime_seeds): written here, not committed.
LOCAL = os.path.join(ROOT, "fuzz", "seeds-local")
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data")

# c3d.org samples already committed in tests/data/corpus (their terms: distributed for testing
# software): their heads are committed seeds. The other vendors of the gait corpus are cut at
# run time only (seeds-local/), so that no more of the corpus enters the repository.
CORPUS_C3D_COMMITTED = (
    "sample_03__gait-pig-nz.c3d",  # Vicon Plug-in Gait, Intel float, 3 plates, events
    "sample_04__sub_labels.c3d",  # Vicon, DEC integer, "Matt:" prefixes, events
    "sample_10__TYPE-2a.c3d",  # Helen Hayes, DEC integer, repeated labels, type-2 plates
    "sample_14__sample14.c3d",  # DEC integer, first frame 25, 3 plates at 800 Hz
    "sample_28__type1.C3D",  # Intel float, one type-1 plate, no Y_SCREEN
)
CORPUS_C3D_LOCAL = (
    "sample_00__Codamotion__codamotion_gaitwands_20150204.c3d",  # Codamotion, 4 plates, 200 Hz
    "sample_00__Innovative_Sports_Training__Gait_with_EMG.c3d",  # IST, EMG analog
    "sample_00__NexGen_Ergonomics__test1.c3d",  # NexGen, no plates, 128 Hz
    "sample_01__Eb015pi.c3d",  # Intel integer, cluster markers
    "sample_07__16bitanalog.c3d",  # Helen Hayes, 16-bit analog
    "sample_10__TYPE-3.c3d",  # DEC integer, 4 Kistler type-3 plates
    "sample_10__TYPE-4a.c3d",  # DEC integer, type-4 plates with CAL_MATRIX
    "sample_11__evart.c3d",  # Motion Analysis EVaRT, DEC integer, 4 plates
    "sample_21__sample21.c3d",  # duplicate labels
    "sample_25__analogfpscale03.c3d",  # "IS070607:" prefixes, analog scaling
)
# Heads of BVH clips (all permissive, see fuzz/README.md): (folder, file, frames).
BVH_CLIPS = (
    ("bvh-locomotion", "cmu_08_08_walk.bvh", 2),  # CMU (cgspeed), CRLF, "Frame Time: .0083333"
    ("bvh-locomotion", "cmu_131_02_start_walk_stop_metres.bvh", 3),  # CMU via bvh11, metres, LF
    ("bvh-locomotion", "100style_neutral_fr_run.bvh", 2),  # 100STYLE (CC BY 4.0), Y X Z order
    ("bvh-locomotion", "adelaide_louise_stepup.bvh", 3),  # OptiTrack (Apache-2.0), "Frames:    N"
)
# OpenSim's TRC reader test files (Apache-2.0, committed in tests/data/opensim-trc): (file, rows).
OPENSIM_TRC = (
    ("dataWithBlanksForMissingMarkers.trc", 3),
    ("dataWithEformat.trc", 3),
    ("dataWithNaNsOfDifferentCases.trc", 3),
    ("gait10dof18musc_walk_CRLF_line_ending.trc", 3),
)


def params_of(b, endian):
    """(name, group id, type, dims, data offset) of every parameter (enough to patch values)."""
    ps = (b[0] - 1) * 512
    end = ps + b[ps + 2] * 512
    pos = ps + 4
    out = []
    while pos + 2 <= end:
        nl = struct.unpack("b", b[pos:pos + 1])[0]
        gid = struct.unpack("b", b[pos + 1:pos + 2])[0]
        if nl == 0 or gid == 0:
            break
        n = abs(nl)
        name = b[pos + 2:pos + 2 + n].decode("latin1")
        nxt = struct.unpack(endian + "h", b[pos + 2 + n:pos + 4 + n])[0]
        if gid > 0:
            nd = b[pos + 5 + n]
            out.append((name, gid, pos + 6 + n + nd))
        else:
            out.append(("GROUP:" + name, -gid, None))
        if nxt == 0:
            break
        pos = pos + 2 + n + nxt
    return out


def params_typed(b, endian):
    """(group:name, type, data offset) of every parameter of a C3D file (enough to patch values)."""
    ps = (b[0] - 1) * 512
    end = ps + b[ps + 2] * 512
    pos = ps + 4
    groups, out = {}, []
    while pos + 2 <= end:
        nl = struct.unpack("b", b[pos:pos + 1])[0]
        gid = struct.unpack("b", b[pos + 1:pos + 2])[0]
        if nl == 0 or gid == 0:
            break
        n = abs(nl)
        name = b[pos + 2:pos + 2 + n].decode("latin1")
        nxt = struct.unpack(endian + "h", b[pos + 2 + n:pos + 4 + n])[0]
        if gid > 0:
            t = struct.unpack("b", b[pos + 4 + n:pos + 5 + n])[0]
            nd = b[pos + 5 + n]
            out.append((gid, name, t, pos + 6 + n + nd))
        else:
            groups[-gid] = name
        if nxt == 0:
            break
        pos = pos + 2 + n + nxt
    return [(groups.get(g, "") + ":" + n, t, at) for g, n, t, at in out]


def pack_float(v, proc):
    """A 4-byte float in the file's encoding (84 Intel, 85 DEC, 86 MIPS)."""
    if proc == 86:
        return struct.pack(">f", v)
    if proc == 85:  # DEC: IEEE x 4, 16-bit words swapped
        b = struct.pack("<f", v * 4.0)
        return b[2:4] + b[0:2]
    return struct.pack("<f", v)


def cut_c3d(path, frames):
    """The head of a real C3D file cut to `frames` frames like walking2's seeds: the header's
    last-frame word, POINT:FRAMES and TRIAL:ACTUAL_END_FIELD are edited (int or float storage of
    each, in the file's processor encoding), then the file is cut after the last frame.
    None if the head would be over 64 KiB (the campaign's -max_len for c3d)."""
    b = bytearray(open(path, "rb").read())
    proc = b[(b[0] - 1) * 512 + 3]
    endian = ">" if proc == 86 else "<"
    first = struct.unpack(endian + "H", b[6:8])[0]
    last = first + frames - 1
    b[8:10] = struct.pack(endian + "H", last)
    for key, t, at in params_typed(b, endian):
        if key in ("POINT:FRAMES", "TRIAL:ACTUAL_END_FIELD"):
            v = frames if key == "POINT:FRAMES" else last
            if t == 2:
                b[at:at + 2] = struct.pack(endian + "h", v if v < 32768 else v - 65536)
            elif t == 4:
                b[at:at + 4] = pack_float(float(v), proc)
            if key == "TRIAL:ACTUAL_END_FIELD" and t == 2:
                b[at + 2:at + 4] = struct.pack(endian + "h", 0)
    is_float = (b[13] & 0x80) if proc == 85 else struct.unpack(endian + "f", b[12:16])[0] < 0
    data_block = struct.unpack(endian + "H", b[16:18])[0]
    n_points = struct.unpack(endian + "H", b[2:4])[0]
    analog_words = struct.unpack(endian + "H", b[4:6])[0]
    frame_bytes = (n_points * 4 + analog_words) * (4 if is_float else 2)
    size = (data_block - 1) * 512 + frames * frame_bytes
    return bytes(b[:size]) if size <= 65536 else None


def cut_walking2(src, frames, endian):
    b = bytearray(open(os.path.join(DATA, src), "rb").read())
    first = struct.unpack(endian + "H", b[6:8])[0]
    last = first + frames - 1
    b[8:10] = struct.pack(endian + "H", last)
    groups = {}
    for name, gid, at in params_of(b, endian):
        if at is None:
            groups[gid] = name[6:]
    for name, gid, at in params_of(b, endian):
        if at is None:
            continue
        key = groups.get(gid, "") + ":" + name
        if key == "POINT:FRAMES":
            b[at:at + 2] = struct.pack(endian + "h", frames)
        if key == "TRIAL:ACTUAL_END_FIELD":
            b[at:at + 4] = struct.pack(endian + "hh", last, 0)
    data_block = struct.unpack(endian + "H", b[16:18])[0]
    n_points = struct.unpack(endian + "H", b[2:4])[0]
    analog_words = struct.unpack(endian + "H", b[4:6])[0]
    frame_bytes = (n_points * 4 + analog_words) * 4  # float storage
    size = (data_block - 1) * 512 + frames * frame_bytes
    return bytes(b[:size])


def chars(strings):
    w = max([len(s) for s in strings] + [1])
    body = b"".join(s.encode().ljust(w) for s in strings)
    if len(strings) == 1:
        return (-1, [w], body)
    return (-1, [w, len(strings)], body)


def ints(vals, dims=()):
    return (2, list(dims), b"".join(struct.pack("<h", v) for v in vals))


def floats(vals, dims=()):
    return (4, list(dims), b"".join(struct.pack("<f", v) for v in vals))


def synthetic(frames, labels, analog, spf, integer, extra, header_events=(), first=1, counts=None):
    """A small Intel C3D (the layout of tests/common/mod.rs). `counts` (ints or floats) stores
    POINT:USED, POINT:FRAMES and ANALOG:USED; some writers store counts as floats."""
    counts = counts or ints
    n_points = len(labels)
    n_analog = len(analog)
    rate = 100.0
    scale = 0.1 if integer else -0.1
    params = [
        ("POINT", "USED", counts([n_points])),
        ("POINT", "RATE", floats([rate])),
        ("POINT", "SCALE", floats([scale])),
        ("POINT", "FRAMES", counts([frames])),
        ("POINT", "UNITS", chars(["mm"])),
        ("POINT", "LABELS", chars(labels)),
        ("POINT", "Y_SCREEN", chars(["+Z"])),
        ("ANALOG", "USED", counts([n_analog])),
        ("ANALOG", "RATE", floats([rate * spf])),
    ] + extra
    groups = []
    for g, _, _ in params:
        if g not in groups:
            groups.append(g)
    ps = bytearray([0, 0x50, 0, 84])
    for i, g in enumerate(groups):
        ps += bytes([len(g), (256 - (i + 1)) & 0xFF]) + g.encode() + struct.pack("<h", 3) + b"\0"
    for g, n, (t, dims, body) in params:
        gid = groups.index(g) + 1
        ps += bytes([len(n), gid]) + n.encode()
        rec = bytes([t & 0xFF, len(dims)]) + bytes(dims) + body + b"\0"
        ps += struct.pack("<h", len(rec) + 2) + rec
    ps += b"\0\0\0\0"
    blocks = (len(ps) + 511) // 512
    ps[2] = blocks
    ps += b"\0" * (blocks * 512 - len(ps))
    h = bytearray(512)
    h[0] = 2
    h[1] = 0x50
    struct.pack_into("<HHHH", h, 2, n_points, n_analog * spf, first, first + frames - 1)
    struct.pack_into("<f", h, 12, scale)
    struct.pack_into("<HH", h, 16, 2 + blocks, spf)
    struct.pack_into("<f", h, 20, rate)
    if header_events:
        struct.pack_into("<HH", h, 298, 12345, len(header_events))
        for i, (label, t) in enumerate(header_events):
            struct.pack_into("<f", h, 304 + 4 * i, t)
            h[396 + 4 * i:400 + 4 * i] = label.encode().ljust(4)[:4]
    data = bytearray()
    for f in range(frames):
        for m in range(n_points):
            xyz = [10.0 * (m + 1) + f, 20.0, 30.0 + f]
            if integer:
                data += b"".join(struct.pack("<h", int(v / 0.1)) for v in xyz) + struct.pack("<h", 0)
            else:
                data += b"".join(struct.pack("<f", v) for v in xyz) + struct.pack("<f", 0.0)
        for s in range(spf):
            for ch in analog:
                v = ch[(f * spf + s) % len(ch)]
                data += struct.pack("<h", int(v)) if integer else struct.pack("<f", v)
    return bytes(h + ps + data)


def corners(n):
    c = []
    for k in range(n):
        x0 = 500.0 * k
        c += [x0 + 500, 600, 0, x0, 600, 0, x0, 0, 0, x0 + 500, 0, 0]
    return c


def c3d_seeds():
    out = {}
    out["walking2_3frames.c3d"] = cut_walking2("walking2.c3d", 3, "<")
    out["walking2_decreal_2frames.c3d"] = cut_walking2("walking2_decreal.c3d", 2, "<")
    out["walking2_mips_2frames.c3d"] = cut_walking2("walking2_mips.c3d", 2, ">")
    six = [[100, 200, 800, 10, 20, 5], [110, 190, 790, 11, 19, 6]]
    load = [x for ch in six for x in ch]
    out["fp1_int.c3d"] = synthetic(
        3, ["A", "B"], [[100, 110], [200, 190], [800, 790], [10, 11], [20, 19], [5, 6]], 2, True,
        [
            ("ANALOG", "LABELS", chars(["Fx", "Fy", "Fz", "X", "Y", "Tz"])),
            ("ANALOG", "UNITS", chars(["N", "N", "N", "mm", "mm", "Nmm"])),
            ("ANALOG", "SCALE", floats([1.0] * 6, [6])),
            ("ANALOG", "OFFSET", ints([0] * 6, [6])),
            ("ANALOG", "GEN_SCALE", floats([1.0])),
            ("FORCE_PLATFORM", "USED", ints([1])),
            ("FORCE_PLATFORM", "TYPE", ints([1], [1])),
            ("FORCE_PLATFORM", "CORNERS", floats(corners(1), [3, 4, 1])),
            ("FORCE_PLATFORM", "ORIGIN", floats([0, 0, -40], [3, 1])),
            ("FORCE_PLATFORM", "CHANNEL", ints([1, 2, 3, 4, 5, 6], [6, 1])),
            ("FORCE_PLATFORM", "ZERO", ints([1, 1], [2])),
        ],
    )
    out["fp3_float.c3d"] = synthetic(
        2, ["A"], [[10 * i + 1, 10 * i + 2] for i in range(8)], 2, False,
        [
            ("ANALOG", "UNITS", chars(["N"] * 8)),
            ("FORCE_PLATFORM", "USED", ints([1])),
            ("FORCE_PLATFORM", "TYPE", ints([3], [1])),
            ("FORCE_PLATFORM", "CORNERS", floats(corners(1), [3, 4, 1])),
            ("FORCE_PLATFORM", "ORIGIN", floats([120, 200, -40], [3, 1])),
            ("FORCE_PLATFORM", "CHANNEL", ints(list(range(1, 9)), [8, 1])),
        ],
    )
    cal = [1.0 if i % 7 == 0 else 0.0 for i in range(36)] * 2
    out["fp4_two_plates.c3d"] = synthetic(
        2, ["A"], [[v] for v in load], 1, False,
        [
            ("ANALOG", "UNITS", chars(["N", "N", "N", "Nmm", "Nmm", "Nmm"] * 2)),
            ("FORCE_PLATFORM", "USED", ints([2])),
            ("FORCE_PLATFORM", "TYPE", ints([4, 2], [2])),
            ("FORCE_PLATFORM", "CORNERS", floats(corners(2), [3, 4, 2])),
            ("FORCE_PLATFORM", "ORIGIN", floats([0, 0, 40, 0, 0, -40], [3, 2])),
            ("FORCE_PLATFORM", "CHANNEL", ints(list(range(1, 13)), [6, 2])),
            ("FORCE_PLATFORM", "CAL_MATRIX", floats(cal, [6, 6, 2])),
            ("TRIAL", "ACTUAL_START_FIELD", ints([1, 0], [2])),
            ("TRIAL", "ACTUAL_END_FIELD", ints([2, 0], [2])),
        ],
    )
    out["events.c3d"] = synthetic(
        4, ["LHEE", "RHEE"], [], 0, False,
        [
            ("EVENT", "USED", ints([2])),
            ("EVENT", "TIMES", floats([0.0, 0.01, 0.0, 0.02], [2, 2])),
            ("EVENT", "LABELS", chars(["Foot Strike", "Foot Off"])),
            ("EVENT", "CONTEXTS", chars(["Left", "Right"])),
            ("PROCESSING", "Bodymass", floats([72.5])),
            ("PROCESSING", "Height", floats([1800.0])),
            ("PROCESSING", "Gender", chars(["F"])),
            ("POINT", "LABELS2", chars(["EXTRA"])),
        ],
        header_events=[("RHS", 0.01), ("LTO", 0.02)],
    )
    out["header_events_int.c3d"] = synthetic(
        2, ["A"], [], 0, True, [], header_events=[("E1", 0.0), ("E2", 0.01)]
    )
    # Counts stored as floats, a trial that starts at frame 5, events in the header and the
    # EVENT group, one type-2 plate whose USED and the data start are floats too.
    blocks_guess = 2  # parameter blocks of this file (checked below)
    f = synthetic(
        3, ["A"], [[100, 110, 120], [0, 1, 2], [700, 800, 900], [0, 0, 0], [0, 0, 0], [1, 2, 3]],
        1, False,
        [
            ("POINT", "DATA_START", floats([2 + blocks_guess])),
            ("ANALOG", "UNITS", chars(["N", "N", "N", "Nmm", "Nmm", "Nmm"])),
            ("FORCE_PLATFORM", "USED", floats([1.0])),
            ("FORCE_PLATFORM", "TYPE", floats([2.0], [1])),
            ("FORCE_PLATFORM", "CORNERS", floats(corners(1), [3, 4, 1])),
            ("FORCE_PLATFORM", "ORIGIN", floats([0, 0, -40], [3, 1])),
            ("FORCE_PLATFORM", "CHANNEL", floats([1, 2, 3, 4, 5, 6], [6, 1])),
            ("FORCE_PLATFORM", "ZERO", floats([1, 2], [2])),
            ("TRIAL", "ACTUAL_START_FIELD", floats([5, 0], [2])),
            ("TRIAL", "ACTUAL_END_FIELD", floats([7, 0], [2])),
            ("EVENT", "USED", floats([1.0])),
            ("EVENT", "TIMES", floats([0.0, 0.05], [2, 1])),
            ("EVENT", "LABELS", chars(["Foot Strike"])),
        ],
        header_events=[("RHS", 0.05)], first=5, counts=floats,
    )
    data_block = struct.unpack("<H", f[16:18])[0]
    assert data_block == 2 + blocks_guess, data_block
    out["float_counts_first5.c3d"] = f
    for name in CORPUS_C3D_COMMITTED:
        head = cut_c3d(os.path.join(DATA, "corpus", name), 2)
        assert head is not None, name
        out["corpus_" + name.split("__")[1].lower().replace(".c3d", "_2frames.c3d")] = head
    return out


def bvh_head(path, frames):
    """The hierarchy of a BVH clip and its first `frames` motion lines, the frame count edited
    (its spacing and line ending kept)."""
    lines = open(path, "rb").read().splitlines(keepends=True)
    m = next(i for i, l in enumerate(lines) if l.strip() == b"MOTION")
    count = lines[m + 1]
    digits = count.rstrip(b"\r\n")
    edited = digits.rstrip(b"0123456789") + str(frames).encode() + count[len(digits):]
    return b"".join(lines[:m + 1]) + edited + b"".join(lines[m + 2:m + 3 + frames])


def trc_head(path, rows):
    """The header of a TRC file and its first `rows` data rows, NumFrames edited to `rows`."""
    lines = open(path, "rb").read().splitlines(keepends=True)
    fields = lines[2].split(b"\t")
    fields[2] = str(rows).encode()
    lines[2] = b"\t".join(fields)
    start = 5
    while start < len(lines) and not lines[start].strip():
        start += 1
    return b"".join(lines[:start + rows])


def head_lines(path, n):
    with open(path, "rb") as f:
        return b"".join(f.readlines()[:n])


def text_seeds():
    out = {}
    trc = os.path.join(DATA, "subject01_static.trc")
    out["trc_static.bin"] = b"\x00" + head_lines(trc, 9)
    out["trc_tiny.bin"] = b"\x00" + (
        b"PathFileType\t4\t(X/Y/Z)\tx.trc\n"
        b"DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        b"60\t60\t2\t2\tmm\n"
        b"Frame#\tTime\tA\t\t\tB\n"
        b"\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
        b"\n"
        b"1\t0.0\t1\t2\t3\t4\t5\t6\n"
        b"2\t0.0167\t1.5\t2\t3\t\t\t\n"
    )
    out["mot_ik.bin"] = b"\x01" + head_lines(os.path.join(DATA, "subject01_walk1_ik.mot"), 15)
    out["mot_grf.bin"] = b"\x01" + head_lines(
        os.path.join(ROOT, "assets", "samples", "subject01_walk1_grf.mot"), 16
    )
    out["sto_grfs.bin"] = b"\x01" + head_lines(os.path.join(DATA, "std_walking2_grfs.sto"), 10)
    out["mot_tiny.bin"] = b"\x01" + (
        b"tiny\nversion=1\nnRows=3\nnColumns=4\ninDegrees=no\nendheader\n"
        b"time\tground_force_vx\tground_force_vy\tground_force_vz\n"
        b"0.0\t1\t500\t2\n0.01\t1\t600\t2\n0.02\t1\t0\t2\n"
    )
    bvh = open(os.path.join(DATA, "131_01.bvh"), "rb").read().splitlines(keepends=True)
    m = next(i for i, l in enumerate(bvh) if l.strip() == b"MOTION")
    out["bvh_cmu_2frames.bin"] = (
        b"\x02" + b"".join(bvh[:m + 1]) + b"Frames: 2\n" + bvh[m + 2] + bvh[m + 3] + bvh[m + 4]
    )
    for name, rows in OPENSIM_TRC:
        out["trc_opensim_" + name.replace(".trc", ".bin")] = b"\x00" + trc_head(
            os.path.join(DATA, "opensim-trc", name), rows)
    for folder, name, frames in BVH_CLIPS:
        path = os.path.join(SHARED, folder, name)
        if not os.path.exists(path):  # a clone without shared/: the committed seed stays
            print(f"text/bvh_{name}: {path} not found, kept as committed")
            continue
        out["bvh_" + name.replace(".bvh", f"_{frames}frames.bin")] = b"\x02" + bvh_head(path, frames)
    out["bvh_tiny.bin"] = b"\x02" + (
        b"HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
        b"  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        b"  JOINT Leg\n  {\n    OFFSET 0 -90 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
        b"    End Site\n    {\n      OFFSET 0 -80 0\n    }\n  }\n}\n"
        b"MOTION\nFrames: 2\nFrame Time: 0.0083333\n"
        b"0 90 0 0 0 0 10 0 0\n1 90 0 5 0 0 20 0 0\n"
    )
    out["bvh_no_channels.bin"] = b"\x02" + (
        b"HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n"
        b"  End Site\n  {\n    OFFSET 0 170 0\n  }\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n"
    )
    return out


def gltf_doc(frames, joints, extras=True):
    """A chain of `joints` nodes, `frames` keyframes; returns (json dict, binary buffer)."""
    bin_ = bytearray()
    views, accessors = [], []

    def add(data, count, kind, comp=5126, normalized=False, stride=None):
        while len(bin_) % 4:
            bin_.append(0)
        view = {"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data)}
        if stride:
            view["byteStride"] = stride
        bin_.extend(data)
        views.append(view)
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": kind}
        if normalized:
            acc["normalized"] = True
        accessors.append(acc)
        return len(accessors) - 1

    times = add(b"".join(struct.pack("<f", f / 30.0) for f in range(frames)), frames, "SCALAR")
    nodes = [{"name": f"j{k}", "translation": [0.0, 0.4, 0.0]} for k in range(joints)]
    for k in range(joints - 1):
        nodes[k]["children"] = [k + 1]
    samplers, channels = [], []
    tr = add(b"".join(struct.pack("<3f", 0.01 * f, 1.0, 0.0) for f in range(frames)), frames, "VEC3")
    samplers.append({"input": times, "output": tr})
    channels.append({"sampler": 0, "target": {"node": 0, "path": "translation"}})
    rot = add(b"".join(struct.pack("<4f", 0, 0, 0.1 * f, 1) for f in range(frames)), frames, "VEC4")
    samplers.append({"input": times, "output": rot, "interpolation": "STEP"})
    channels.append({"sampler": 1, "target": {"node": 1 % joints, "path": "rotation"}})
    if extras and joints > 2:
        short = add(b"".join(struct.pack("<4h", 0, 3000 * f, 0, 32767) for f in range(frames)),
                    frames, "VEC4", 5122, True)
        samplers.append({"input": times, "output": short})
        channels.append({"sampler": 2, "target": {"node": 2, "path": "rotation"}})
        cubic = add(b"".join(struct.pack("<4b", 0, 0, 0, 127) * 3 for f in range(frames)),
                    3 * frames, "VEC4", 5120, True)
        samplers.append({"input": times, "output": cubic, "interpolation": "CUBICSPLINE"})
        channels.append({"sampler": 3, "target": {"node": joints - 1, "path": "rotation"}})
        # Interleaved: scale and an unused vector in one view of stride 24.
        inter = b"".join(struct.pack("<3f3f", 1, 1 + 0.1 * f, 1, 9, 9, 9) for f in range(frames))
        sc = add(inter, frames, "VEC3", stride=24)
        samplers.append({"input": times, "output": sc})
        channels.append({"sampler": 4, "target": {"node": 1, "path": "scale"}})
        channels.append({"sampler": 0, "target": {"node": 0, "path": "weights"}})
        nodes[0]["matrix"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0.9, 0, 1]
        del nodes[0]["translation"]
    doc = {
        "asset": {"version": "2.0", "generator": "make_seeds.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "skins": [{"joints": list(range(joints))}],
        "animations": [{"samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": len(bin_)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    return doc, bytes(bin_)


def glb(doc, bin_):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    b = bytes(bin_) + b"\0" * (-len(bin_) % 4)
    total = 12 + 8 + len(js) + 8 + len(b)
    return (b"glTF" + struct.pack("<II", 2, total) + struct.pack("<I", len(js)) + b"JSON" + js
            + struct.pack("<I", len(b)) + b"BIN\0" + b)


def gltf_seeds():
    out = {}
    for name, frames, joints, extras in (("tiny", 2, 2, False), ("paths", 4, 4, True)):
        doc, bin_ = gltf_doc(frames, joints, extras)
        out[name + ".glb"] = glb(doc, bin_)
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(
            bin_).decode()
        out[name + ".gltf"] = json.dumps(doc, indent=1).encode()
    return out


def osim_seeds():
    import xml.etree.ElementTree as ET
    tree = ET.parse(os.path.join(DATA, "subject01_simbody.osim"))
    model = tree.getroot().find("Model")
    keep = {
        "BodySet": ("pelvis", "femur_r", "tibia_r"),
        "JointSet": ("ground_pelvis", "hip_r", "knee_r"),
        "MarkerSet": ("R.ASIS", "L.ASIS", "V.Sacral", "R.Thigh.Upper", "R.Shank.Upper"),
    }
    for child in list(model):
        if child.tag in keep:
            objects = child.find("objects")
            for o in list(objects):
                if o.get("name") not in keep[child.tag]:
                    objects.remove(o)
        elif child.tag.endswith("Set") or child.tag in ("Ground",):
            model.remove(child)
    for parent in model.iter():
        for g in list(parent):
            if g.tag in ("attached_geometry", "WrapObjectSet", "frame_geometry", "FrameGeometry"):
                parent.remove(g)
    out = {"gait2354_leg.osim": ET.tostring(tree.getroot(), encoding="utf-8")}
    out["v3_two_bodies.osim"] = b"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000">
<Model name="v3">
<BodySet><objects>
<Body name="ground"><mass>0</mass><mass_center>0 0 0</mass_center></Body>
<Body name="pelvis"><mass>11.7</mass><mass_center>-0.07 0 0</mass_center>
<Joint><FreeJoint name="ground_pelvis"><parent_body>ground</parent_body>
<location_in_parent>0 0.9 0</location_in_parent><location>0 0 0</location></FreeJoint></Joint></Body>
<Body name="femur_r"><mass>9.3</mass><mass_center>0 -0.17 0</mass_center>
<Joint><CustomJoint name="hip_r"><parent_body>pelvis</parent_body>
<location_in_parent>-0.07 -0.066 0.083</location_in_parent><location>0 0 0</location>
<SpatialTransform><TransformAxis name="translation1"><coordinates></coordinates>
<function><Constant><value>0</value></Constant></function></TransformAxis></SpatialTransform>
</CustomJoint></Joint></Body>
</objects></BodySet>
<MarkerSet><objects>
<Marker name="R.ASIS"><body>pelvis</body><location>0.01 0.01 0.12</location></Marker>
</objects></MarkerSet>
</Model>
</OpenSimDocument>
"""
    return out


def markerset_seeds():
    d = os.path.join(ROOT, "assets", "markersets")
    return {n: open(os.path.join(d, n), "rb").read() for n in sorted(os.listdir(d))
            if n.endswith(".json")}


def session_seeds():
    one = {"version": 1, "trial": "walking2.c3d", "labels": [
        {"event": "heel_strike", "side": "left", "time_s": 0.512},
        {"event": "toe_off", "side": "right", "time_s": 0.644}], "settings": {}}
    two = {"version": 1, "trial": "walk.trc", "labels": [
        {"event": "toe_off", "side": "left", "time_s": 1.25}], "settings": {"zoom": 2, "x": [1]}}
    return {"labels.json": json.dumps(one, indent=2).encode(),
            "settings.json": json.dumps(two).encode()}


def analyze_seeds():
    # [frames, first frame, options] then edits [op, marker, frame, value].
    return {
        "plain_34.bin": bytes([31, 10, 0]),
        "mass_hybrid.bin": bytes([20, 0, 0x11 | (2 << 1)]),
        "no_grf_edits.bin": bytes([31, 40, 0x40, 0, 3, 4, 0, 1, 5, 0, 0, 3, 7, 2, 20]),
        "lost_marker.bin": bytes([25, 60, 0x05, 1, 0, 0, 0, 7, 1, 0, 0]),
        "events.bin": bytes([31, 5, 0x80 | 3, 5, 2, 0, 3]),
    }


def runtime_seeds():
    """Seeds from the gait corpus in shared/ that are not committed (see CORPUS_C3D_LOCAL):
    written to fuzz/seeds-local/c3d, which run_campaign.sh adds to the corpus when present."""
    d = os.path.join(SHARED, "gait-corpus", "c3d")
    out = {}
    for name in CORPUS_C3D_LOCAL:
        path = os.path.join(d, name)
        if not os.path.exists(path):
            print(f"seeds-local/c3d: {path} not found, skipped")
            continue
        head = cut_c3d(path, 2)
        if head is None:
            print(f"seeds-local/c3d: {name}: head over 64 KiB, skipped")
            continue
        out[name.split("__", 1)[1].lower().replace("__", "_").replace(".c3d", "_2frames.c3d")] = head
    return out


def main():
    d = os.path.join(LOCAL, "c3d")
    os.makedirs(d, exist_ok=True)
    for name, data in runtime_seeds().items():
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
        print(f"seeds-local/c3d/{name}: {len(data)} bytes (not committed)")
    for sub, seeds in (("c3d", c3d_seeds()), ("text", text_seeds()), ("gltf", gltf_seeds()),
                       ("osim", osim_seeds()), ("markerset", markerset_seeds()),
                       ("session", session_seeds()), ("analyze", analyze_seeds())):
        d = os.path.join(OUT, sub)
        os.makedirs(d, exist_ok=True)
        for name, data in seeds.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)
            print(f"{sub}/{name}: {len(data)} bytes")


if __name__ == "__main__":
    main()
