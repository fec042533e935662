//! Inputs found by the fuzz targets in fuzz/ (see fuzz/README.md), minimised, each of which
//! made a reader panic, hang or allocate from an unchecked count. Every reader must return Ok
//! or Err on them. The files are in tests/data/fuzz/; the seeds the fuzzers start from
//! (fuzz/seeds/) must keep reading.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{write, C3dSpec, Value};

use locoproof::io::c3d::{self, C3dError, ReadOptions};
use locoproof::io::{read_bytes, OpenOptions, ReadError};
use locoproof::trial::Trial;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fuzz_file(name: &str) -> Vec<u8> {
    let p = root().join("tests/data/fuzz").join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn read_c3d(bytes: &[u8]) -> Result<Trial, C3dError> {
    c3d::read(bytes, &ReadOptions::default())
}

fn read_text(name: &str, text: &str) -> Result<Trial, ReadError> {
    read_bytes(Path::new(name), text.as_bytes(), &OpenOptions::default())
}

fn bad_parameter(e: &C3dError) -> &str {
    match e {
        C3dError::BadParameter { why, .. } => why,
        other => panic!("expected BadParameter, got {other:?}"),
    }
}

#[test]
fn seeds_of_the_fuzzers_read() {
    for sub in ["c3d", "text", "gltf", "osim", "markerset", "session"] {
        let dir = root().join("fuzz/seeds").join(sub);
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let text = || std::str::from_utf8(&bytes).unwrap();
            let result = match sub {
                "c3d" => read_c3d(&bytes).map(drop).map_err(|e| e.to_string()),
                // As fuzz_targets/text.rs: the first byte picks the file name.
                "text" => {
                    let name = ["x.trc", "x.mot", "x.bvh"][usize::from(bytes[0] % 3)];
                    read_bytes(Path::new(name), &bytes[1..], &OpenOptions::default())
                        .map(drop)
                        .map_err(|e| e.to_string())
                }
                "gltf" => locoproof::io::gltf::read(&bytes, &|_, _| Err("no files".into()))
                    .map(drop)
                    .map_err(|e| e.to_string()),
                "osim" => locoproof::io::osim::parse(text())
                    .map(drop)
                    .map_err(|e| e.to_string()),
                "markerset" => locoproof::model::markerset::MarkerSet::parse(text(), "seed")
                    .map(drop)
                    .map_err(|e| e.to_string()),
                _ => locoproof::session::parse(&path, text())
                    .map(drop)
                    .map_err(|e| e.to_string()),
            };
            if let Err(e) = result {
                panic!("seed {} does not read: {e}", path.display());
            }
            n += 1;
        }
        assert!(n >= 2, "{}: only {n} seeds", dir.display());
    }
}

// ---- Found by the c3d fuzz target (minimised inputs in tests/data/fuzz/) ----

/// A group record with id byte 0x80 (−128): the reader negated it to find the group number,
/// which overflows an i8 (panic in debug builds, a wrong key in release).
#[test]
fn group_id_minus_128_does_not_overflow() {
    let bytes = fuzz_file("group_id_neg128.c3d");
    assert_eq!(
        &bytes[0x31b..0x31d],
        &[0x80, 0x80],
        "the input's second record is a group with id −128"
    );
    c3d::parse_structure(&bytes).expect("the parameter section parses");
    // The 1024-byte input's header promises 2 frames from block 14.
    assert!(matches!(
        read_c3d(&bytes),
        Err(C3dError::Truncated { frames: 2, .. })
    ));
}

/// A parameter with 255 dimensions of 255: the element count fits a usize, the byte count
/// (count × 4) did not (overflow panic in debug, a wrapped bound in release).
#[test]
fn parameter_byte_count_overflow_is_an_error() {
    let bytes = fuzz_file("param_size_overflow.c3d");
    let e = read_c3d(&bytes).unwrap_err();
    assert!(
        bad_parameter(&e).contains("run past the section end"),
        "{e}"
    );
}

// ---- Found by reading the code while triaging (no fuzzer run reached them: they need a
// count stored as a float, or two fields changed at once); inputs built here. ----

fn spec() -> C3dSpec {
    C3dSpec {
        rate_hz: 100.0,
        first_frame: 1,
        labels: vec!["A".into()],
        points: vec![vec![[1.0, 2.0, 3.0]]; 3],
        analog_per_frame: 0,
        analog: vec![],
        integer: false,
        point_scale: 0.1,
        extra: vec![],
    }
}

fn plate_extra(zero: Value) -> Vec<(&'static str, &'static str, Value)> {
    let corners = vec![
        1.0, 1.0, 0.0, -1.0, 1.0, 0.0, -1.0, -1.0, 0.0, 1.0, -1.0, 0.0,
    ];
    vec![
        ("FORCE_PLATFORM", "USED", Value::Ints(vec![1], vec![])),
        ("FORCE_PLATFORM", "TYPE", Value::Ints(vec![2], vec![1])),
        (
            "FORCE_PLATFORM",
            "CORNERS",
            Value::Floats(corners, vec![3, 4, 1]),
        ),
        (
            "FORCE_PLATFORM",
            "CHANNEL",
            Value::Ints(vec![1, 2, 3, 4, 5, 6], vec![6, 1]),
        ),
        ("FORCE_PLATFORM", "ZERO", zero),
    ]
}

fn quick<T>(f: impl FnOnce() -> T) -> T {
    let t0 = Instant::now();
    let out = f();
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "took {:?}",
        t0.elapsed()
    );
    out
}

/// POINT:DATA_START stored as a float −1 became a huge block number; × 512 overflowed.
#[test]
fn negative_float_data_start_is_an_error() {
    let mut s = spec();
    s.extra = vec![("POINT", "DATA_START", Value::Floats(vec![-1.0], vec![]))];
    match read_c3d(&write(&s)).unwrap_err() {
        C3dError::BadValue { param, .. } => assert_eq!(param, "POINT:DATA_START"),
        other => panic!("{other:?}"),
    }
}

/// TRIAL:ACTUAL_*_FIELD stored as floats with a negative high word: (word as u64) × 65536
/// overflowed. Such fields are now ignored with a warning.
#[test]
fn float_actual_fields_out_of_range_are_ignored() {
    let mut s = spec();
    s.extra = vec![
        (
            "TRIAL",
            "ACTUAL_START_FIELD",
            Value::Floats(vec![1.0, -1.0], vec![2]),
        ),
        (
            "TRIAL",
            "ACTUAL_END_FIELD",
            Value::Floats(vec![1.0, -1.0], vec![2]),
        ),
    ];
    let t = read_c3d(&write(&s)).unwrap();
    assert_eq!(t.markers.frames, 3);
    assert!(t.warnings.iter().any(|w| w.contains("ACTUAL_START_FIELD")));
}

/// An event at −1e30 s in a trial starting at frame 5: its frame saturated to i64::MIN and
/// subtracting the first frame overflowed.
#[test]
fn extreme_event_time_does_not_overflow() {
    let mut s = spec();
    s.first_frame = 5;
    s.extra = vec![
        ("EVENT", "USED", Value::Ints(vec![1], vec![])),
        (
            "EVENT",
            "TIMES",
            Value::Floats(vec![0.0, -1e30], vec![2, 1]),
        ),
    ];
    let t = read_c3d(&write(&s)).unwrap();
    assert_eq!(t.events.len(), 1);
    assert_eq!(t.events[0].frame, i64::MIN);
}

/// FORCE_PLATFORM:USED stored as the float 1e9: the reader looped a billion times, pushing a
/// warning each time (a hang and gigabytes of strings).
#[test]
fn huge_force_platform_used_is_bounded_by_the_type_entries() {
    let mut s = spec();
    s.analog_per_frame = 1;
    s.analog = vec![vec![0.0; 3]; 6];
    s.extra = plate_extra(Value::Ints(vec![1, 1], vec![2]));
    s.extra[0] = ("FORCE_PLATFORM", "USED", Value::Floats(vec![1e9], vec![]));
    let t = quick(|| read_c3d(&write(&s))).unwrap();
    assert_eq!(t.force_plates.len(), 1);
    let w: Vec<_> = t
        .warnings
        .iter()
        .filter(|w| w.contains("USED is"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", t.warnings);
}

/// ANALOG:USED stored as the float 1e9 with ANALOG:RATE giving 0 samples per frame: nothing
/// bounded the channel count, and a billion channels (24 GB of vectors, a billion labels)
/// were allocated.
#[test]
fn huge_analog_used_is_an_error() {
    let mut s = spec();
    s.extra = vec![
        ("ANALOG", "USED", Value::Floats(vec![1e9], vec![])),
        ("ANALOG", "RATE", Value::Floats(vec![1.0], vec![])),
    ];
    match quick(|| read_c3d(&write(&s))).unwrap_err() {
        C3dError::BadValue { param, .. } => assert_eq!(param, "ANALOG:USED"),
        other => panic!("{other:?}"),
    }
}

/// No points and no analog (frames of 0 bytes), header last frame 65535 and POINT:FRAMES a
/// float 1e18: the size check cannot bound such a count, and the frame loop ran 1e18 times.
#[test]
fn huge_point_frames_with_empty_frames_does_not_hang() {
    let mut s = spec();
    s.labels = vec![];
    s.points = vec![vec![]; 3];
    s.extra = vec![("POINT", "FRAMES", Value::Floats(vec![1e18], vec![]))];
    let mut b = write(&s);
    b[8..10].copy_from_slice(&65535u16.to_le_bytes());
    let t = quick(|| read_c3d(&b)).unwrap();
    assert_eq!(t.markers.frames, 65535, "POINT:FRAMES 1e18 is not taken");
}

/// FORCE_PLATFORM:ZERO as floats 1e30 with baseline correction on: (first − 1) × samples per
/// frame overflowed in the force-plate code.
#[test]
fn huge_zero_range_with_baseline_correction_does_not_overflow() {
    let mut s = spec();
    s.analog_per_frame = 20;
    s.analog = vec![vec![0.0; 60]; 6];
    s.extra = plate_extra(Value::Floats(vec![1e30, 1e30], vec![2]));
    let opts = ReadOptions {
        baseline_correction: true,
        ..ReadOptions::default()
    };
    let t = c3d::read(&write(&s), &opts).unwrap();
    assert_eq!(t.ground_reactions.len(), 1);
    assert_eq!(t.ground_reactions[0].len(), 60);
}

fn text_why(e: ReadError) -> String {
    match e {
        ReadError::Text { cause, .. } => cause.why,
        other => panic!("{other:?}"),
    }
}

/// `Frames: 1e20` with two channels: frames × channels overflowed.
#[test]
fn bvh_frame_count_overflow_is_an_error() {
    let t = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xposition Yposition\n}\n\
             MOTION\nFrames: 1e20\nFrame Time: 0.01\n";
    let why = text_why(read_text("x.bvh", t).unwrap_err());
    assert!(why.contains("more values than can exist"), "{why}");
}

/// No channels and `Frames: 1e15`: there is no motion data to check the count against, and
/// joints × frames world transforms (96 PB) were allocated.
#[test]
fn bvh_frames_without_channels_is_an_error() {
    let t = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1e15\n\
             Frame Time: 0.01\n";
    let why = text_why(read_text("x.bvh", t).unwrap_err());
    assert!(why.contains("no channels"), "{why}");
}

/// Many channel-less joints and a long motion: joints × frames poses are bounded (not a crash
/// the fuzzer found: a hardening, since a few hundred kilobytes of text could otherwise ask
/// for hundreds of gigabytes).
#[test]
fn bvh_joint_poses_are_bounded() {
    let mut t = String::from("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n");
    for i in 0..1000 {
        t.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n}}\n"));
    }
    t.push_str("}\nMOTION\nFrames: 50000\nFrame Time: 0.01\n");
    // The motion data is there (one channel), so the old frame check passed: these ~110 kB
    // asked for 1001 × 50000 poses, about 6 GB.
    t.push_str(&"0\n".repeat(50_000));
    let why = text_why(read_text("x.bvh", &t).unwrap_err());
    assert!(why.contains("joint poses"), "{why}");
}

// ---- Found by the markerset fuzz target ----

/// A marker set whose calibrated point was `7.777777777777776e54` m (the fuzzer's input had a
/// 56-digit number, which serialises to that): serde_json's default float parser is not
/// correctly rounded, so the set written by `--save-markerset` read back one ulp away
/// (…776e54 → …777e54). JSON numbers are now parsed correctly rounded (serde_json
/// `float_roundtrip`): a number reads as `str::parse` reads it, and a written set or session
/// reads back bit for bit.
#[test]
fn json_numbers_round_trip_bit_for_bit() {
    use locoproof::model::markerset::MarkerSet;
    for x in [
        "7.777777777777776e54",
        "77777777777777777777777777777777777707777777777777777770.00086",
        "0.30000000000000004",
        "1.2345678901234567e-300",
    ] {
        let text = format!(
            r#"{{"name": "x", "description": "", "requires": [],
            "pelvis": {{"rasi": "A", "lasi": "B", "sacrum": ["C"]}},
            "centres": {{"l_ankle": {{"cluster": ["A", "B", "C"], "local_m": [{x}, -0.09137, 0.1]}}}}}}"#
        );
        let set = MarkerSet::parse(&text, "fuzz.json").unwrap();
        let v = serde_json::to_value(&set).unwrap();
        let read = v["centres"]["l_ankle"]["local_m"][0].as_f64().unwrap();
        assert_eq!(read.to_bits(), x.parse::<f64>().unwrap().to_bits(), "{x}");
        let once = serde_json::to_string(&set).unwrap();
        let again = serde_json::to_string(&MarkerSet::parse(&once, "again.json").unwrap()).unwrap();
        assert_eq!(once, again, "{x}");
    }
    let mut s = locoproof::session::Session::new("t.trc");
    for t in [0.1 + 0.2, 1.0 / 3.0, 123456.789e-7, 7.777777777777776e54] {
        s.labels.push(locoproof::session::Label {
            event: locoproof::session::GaitEvent::HeelStrike,
            side: locoproof::session::Foot::Left,
            time_s: t,
        });
    }
    let back = locoproof::session::parse(Path::new("t.json"), &s.to_json().unwrap()).unwrap();
    assert_eq!(back.sorted_labels(), s.sorted_labels());
}
