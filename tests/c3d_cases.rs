//! C3D cases the real files lack, built with known answers (tests/common writes them), and the
//! damaged-file cases of tests/data/README.md: every one must give a clear error or a clearly
//! reduced result, never a panic and never an allocation from an unchecked count.

mod common;

use std::path::{Path, PathBuf};

use common::{write, C3dSpec, Value};
use glam::DVec3;
use locoproof::io::c3d::{self, C3dError, ReadOptions};
use locoproof::trial::Side;

fn spec(frames: usize) -> C3dSpec {
    C3dSpec {
        rate_hz: 100.0,
        first_frame: 1,
        labels: vec!["A".into(), "B".into()],
        points: (0..frames)
            .map(|f| vec![[f as f32, 2.0, 3.0], [10.0, 20.0 + f as f32, 30.0]])
            .collect(),
        analog_per_frame: 0,
        analog: vec![],
        integer: false,
        point_scale: 0.1,
        extra: vec![],
    }
}

fn read(bytes: &[u8]) -> Result<locoproof::trial::Trial, C3dError> {
    c3d::read(bytes, &ReadOptions::default())
}

/// The plates' values as the file gives them (no checks): the plate-type decoding alone.
fn read_unchecked(bytes: &[u8]) -> Result<locoproof::trial::Trial, C3dError> {
    let opts = ReadOptions {
        check: false,
        ..ReadOptions::default()
    };
    c3d::read(bytes, &opts)
}

#[test]
fn events_from_the_event_group_with_contexts_and_frame_offset() {
    let mut s = spec(50);
    s.first_frame = 11; // the stored trial starts at frame 11 of the capture
    let times = [0.0f32, 0.15, 0.0, 0.32, 1.0, 0.01]; // (minutes, seconds) pairs
    s.extra = vec![
        ("EVENT", "USED", Value::Ints(vec![3], vec![])),
        ("EVENT", "TIMES", Value::Floats(times.to_vec(), vec![2, 3])),
        (
            "EVENT",
            "LABELS",
            Value::Chars(vec![
                "Foot Strike".into(),
                "Foot Off".into(),
                "Event".into(),
            ]),
        ),
        (
            "EVENT",
            "CONTEXTS",
            Value::Chars(vec!["Left".into(), "Right".into(), "General".into()]),
        ),
    ];
    let t = read(&write(&s)).unwrap();
    assert!((t.first_frame_time_s - 0.10).abs() < 1e-12);
    assert_eq!(t.events.len(), 3);
    let e = &t.events[0];
    assert_eq!((e.label.as_str(), e.context), ("Foot Strike", Side::Left));
    assert!((e.time_s - 0.15).abs() < 1e-6);
    assert_eq!(
        e.frame, 5,
        "index = round(t·rate) − (first_frame − 1) = 15 − 10"
    );
    assert_eq!(t.events[1].context, Side::Right);
    assert_eq!(t.events[1].frame, 22);
    assert!(
        (t.events[2].time_s - 60.01).abs() < 1e-4,
        "minutes are counted"
    );
}

#[test]
fn many_events_are_not_limited_by_the_header_block() {
    let mut s = spec(20);
    let n = 60;
    let times: Vec<f32> = (0..n).flat_map(|i| [0.0, i as f32 * 0.01]).collect();
    s.extra = vec![
        ("EVENT", "USED", Value::Ints(vec![n as i16], vec![])),
        ("EVENT", "TIMES", Value::Floats(times, vec![2, n as u8])),
        (
            "EVENT",
            "LABELS",
            Value::Chars((0..n).map(|i| format!("E{i}")).collect()),
        ),
        ("EVENT", "CONTEXTS", Value::Chars(vec!["Left".into(); n])),
    ];
    let t = read(&write(&s)).unwrap();
    assert_eq!(t.events.len(), n);
    assert_eq!(t.events[59].label, "E59");
}

#[test]
fn integer_storage_scale_and_missing_markers() {
    let mut s = spec(4);
    s.integer = true;
    s.point_scale = 0.5;
    s.points[1][0] = [0.0, 0.0, 0.0]; // a gap stored as exact zeros
    s.points[2][1] = [f32::NAN; 3]; // a gap stored with residual −1
    let t = read(&write(&s)).unwrap();
    let b = t.markers.at(0, 1);
    assert!(
        (b - DVec3::new(0.010, 0.020, 0.030)).length() < 1e-12,
        "{b}"
    );
    assert!(t.markers.at(1, 0).is_nan());
    assert!(t.markers.at(2, 1).is_nan());
    assert!((t.markers.missing_fraction() - 2.0 / 8.0).abs() < 1e-12);
}

#[test]
fn duplicate_labels_are_kept() {
    let mut s = spec(3);
    s.labels = vec!["LTOE".into(), "LTOE".into()];
    let t = read(&write(&s)).unwrap();
    assert_eq!(t.markers.labels, vec!["LTOE", "LTOE"]);
}

#[test]
fn subject_from_processing_group() {
    let mut s = spec(3);
    s.extra = vec![
        ("PROCESSING", "Bodymass", Value::Floats(vec![72.5], vec![])),
        ("PROCESSING", "Height", Value::Floats(vec![1780.0], vec![])),
    ];
    let t = read(&write(&s)).unwrap();
    assert_eq!(t.subject.mass_kg, Some(72.5));
    assert!((t.subject.height_m.unwrap() - 1.78).abs() < 1e-9);
}

/// A plate in the lab with its x along lab +x, y along lab −y and z down (lab Z up), centre
/// (0.3, 0.2, 0). The load: reaction (20, 30, 700) N in the lab at plate-frame point
/// `cop_plate` with free moment `tz_plate` about the plate z axis.
struct PlateCase {
    corners_mm: Vec<f32>,
    centre: DVec3,
    force_plate: DVec3,
    cop_plate: DVec3,
    tz_plate_nm: f64,
}

fn plate_case() -> PlateCase {
    let (cx, cy) = (300.0f32, 200.0f32);
    let (hx, hy) = (250.0f32, 150.0f32);
    // Corner k sits in plate quadrant +x+y, −x+y, −x−y, +x−y; plate y = −lab y.
    let q = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];
    let corners_mm = q
        .iter()
        .flat_map(|(sx, sy)| [cx + sx * hx, cy - sy * hy, 0.0])
        .collect();
    PlateCase {
        corners_mm,
        centre: DVec3::new(0.3, 0.2, 0.0),
        // Reaction (20, 30, 700) in the lab is (20, −30, −700) in the plate frame.
        force_plate: DVec3::new(20.0, -30.0, -700.0),
        cop_plate: DVec3::new(0.1, 0.05, 0.0),
        tz_plate_nm: 4.0,
    }
}

fn plate_spec(
    plate_type: i16,
    channels: Vec<Vec<f32>>,
    origin_mm: [f32; 3],
    extra: Vec<(&'static str, &'static str, Value)>,
) -> C3dSpec {
    let case = plate_case();
    let mut s = spec(5);
    s.analog_per_frame = 2;
    let n = channels.len();
    s.analog = channels.into_iter().map(|v| vec![v[0]; 10]).collect();
    let mut x = vec![
        ("FORCE_PLATFORM", "USED", Value::Ints(vec![1], vec![])),
        (
            "FORCE_PLATFORM",
            "TYPE",
            Value::Ints(vec![plate_type], vec![1]),
        ),
        (
            "FORCE_PLATFORM",
            "CORNERS",
            Value::Floats(case.corners_mm.clone(), vec![3, 4, 1]),
        ),
        (
            "FORCE_PLATFORM",
            "ORIGIN",
            Value::Floats(origin_mm.to_vec(), vec![3, 1]),
        ),
        (
            "FORCE_PLATFORM",
            "CHANNEL",
            Value::Ints((1..=n as i16).collect(), vec![n as u8, 1]),
        ),
        (
            "ANALOG",
            "UNITS",
            Value::Chars(
                vec![
                    "N".into(),
                    "N".into(),
                    "N".into(),
                    "Nmm".into(),
                    "Nmm".into(),
                    "Nmm".into(),
                    "N".into(),
                    "N".into(),
                ][..n]
                    .to_vec(),
            ),
        ),
    ];
    x.extend(extra);
    s.extra = x;
    s
}

fn check_reaction(bytes: &[u8]) {
    let case = plate_case();
    let t = read_unchecked(bytes).unwrap();
    assert_eq!(t.ground_reactions.len(), 1, "{:?}", t.warnings);
    let g = &t.ground_reactions[0];
    assert_eq!(g.rate_hz, 200.0);
    let f = g.force_n[3];
    assert!(
        (f - DVec3::new(20.0, 30.0, 700.0)).length() < 1e-3,
        "force {f}"
    );
    let want_cop = case.centre + DVec3::new(case.cop_plate.x, -case.cop_plate.y, 0.0);
    assert!(
        (g.cop_m[3] - want_cop).length() < 1e-6,
        "COP {} vs {want_cop}",
        g.cop_m[3]
    );
    // The plate z axis points down, so a free moment +T about it is −T about the lab vertical.
    assert!(
        (g.free_moment_nm[3] + case.tz_plate_nm).abs() < 1e-3,
        "free moment {}",
        g.free_moment_nm[3]
    );
}

/// Channels of a type 2 plate for a point load: M_O = (P − O) × F + T_z ẑ, O the transducer
/// origin (ORIGIN is the surface centre relative to O, so O = −ORIGIN from the centre).
fn type2_channels(origin_m: DVec3) -> [f64; 6] {
    let c = plate_case();
    let o = -origin_m;
    let m = (c.cop_plate - o).cross(c.force_plate) + DVec3::new(0.0, 0.0, c.tz_plate_nm);
    let f = c.force_plate;
    [f.x, f.y, f.z, m.x * 1000.0, m.y * 1000.0, m.z * 1000.0]
}

#[test]
fn plate_type_2_point_load() {
    let origin = DVec3::new(0.0, 0.0, -0.04);
    let ch = type2_channels(origin);
    let s = plate_spec(
        2,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [0.0, 0.0, 40.0],
        vec![],
    );
    // ORIGIN z stored positive, as many files do: it is read as −40 mm.
    check_reaction(&write(&s));
}

#[test]
fn plate_type_4_applies_the_calibration_matrix() {
    let origin = DVec3::new(0.0, 0.0, -0.04);
    let ch = type2_channels(origin);
    // CAL_MATRIX = 2·I: the stored channels are half the calibrated ones.
    let mut cal = vec![0.0f32; 36];
    for i in 0..6 {
        cal[i * 6 + i] = 2.0;
    }
    let s = plate_spec(
        4,
        ch.iter().map(|&v| vec![(v / 2.0) as f32]).collect(),
        [0.0, 0.0, -40.0],
        vec![(
            "FORCE_PLATFORM",
            "CAL_MATRIX",
            Value::Floats(cal, vec![6, 6, 1]),
        )],
    );
    check_reaction(&write(&s));
}

#[test]
fn plate_type_1_cop_channels() {
    let c = plate_case();
    let f = c.force_plate;
    let ch = [
        f.x,
        f.y,
        f.z,
        c.cop_plate.x * 1000.0,
        c.cop_plate.y * 1000.0,
        c.tz_plate_nm * 1000.0,
    ];
    let mut s = plate_spec(
        1,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [0.0, 0.0, 0.0],
        vec![],
    );
    s.extra
        .retain(|(g, n, _)| !(*g == "ANALOG" && *n == "UNITS"));
    s.extra.push((
        "ANALOG",
        "UNITS",
        Value::Chars(vec![
            "N".into(),
            "N".into(),
            "N".into(),
            "mm".into(),
            "mm".into(),
            "Nmm".into(),
        ]),
    ));
    check_reaction(&write(&s));
}

#[test]
fn plate_type_3_kistler_sensors_by_the_lever_rule() {
    // Four vertical sensors at (±a, ±b) share the load by the lever rule; horizontal pairs
    // carry half the shear each, so the shear acts on the centre lines and its moment about
    // the COP is the free moment: T_z = −(COP × F_shear)_z in the plate frame.
    let c = plate_case();
    let (a, b) = (0.21, 0.32);
    let (x, y) = (c.cop_plate.x, c.cop_plate.y);
    let fz = c.force_plate.z;
    let w = [
        (a + x) * (b + y),
        (a - x) * (b + y),
        (a - x) * (b - y),
        (a + x) * (b - y),
    ];
    let fzs: Vec<f64> = w.iter().map(|wi| fz * wi / (4.0 * a * b)).collect();
    let ch = [
        c.force_plate.x / 2.0,
        c.force_plate.x / 2.0,
        c.force_plate.y / 2.0,
        c.force_plate.y / 2.0,
        fzs[0],
        fzs[1],
        fzs[2],
        fzs[3],
    ];
    let s = plate_spec(
        3,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [(a * 1000.0) as f32, (b * 1000.0) as f32, 0.0],
        vec![],
    );
    let t = read_unchecked(&write(&s)).unwrap();
    let g = &t.ground_reactions[0];
    let want_cop = c.centre + DVec3::new(x, -y, 0.0);
    assert!((g.force_n[2] - DVec3::new(20.0, 30.0, 700.0)).length() < 1e-3);
    assert!(
        (g.cop_m[2] - want_cop).length() < 1e-5,
        "COP {} vs {want_cop}",
        g.cop_m[2]
    );
    let tz_plate = -(x * c.force_plate.y - y * c.force_plate.x);
    assert!(
        (g.free_moment_nm[2] + tz_plate).abs() < 1e-3,
        "free moment {} vs {}",
        g.free_moment_nm[2],
        -tz_plate
    );
}

#[test]
fn unsupported_plate_type_is_skipped_not_fatal() {
    let ch = type2_channels(DVec3::ZERO);
    let s = plate_spec(
        7,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [0.0; 3],
        vec![],
    );
    let t = read(&write(&s)).unwrap();
    assert!(t.ground_reactions.is_empty());
    assert!(
        t.warnings.iter().any(|w| w.contains("type 7")),
        "{:?}",
        t.warnings
    );
    assert_eq!(t.frames(), 5, "markers still load");
}

#[test]
fn missing_channel_parameter_is_skipped_not_fatal() {
    let ch = type2_channels(DVec3::ZERO);
    let mut s = plate_spec(
        2,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [0.0; 3],
        vec![],
    );
    s.extra
        .retain(|(g, n, _)| !(*g == "FORCE_PLATFORM" && *n == "CHANNEL"));
    let t = read(&write(&s)).unwrap();
    assert!(t.warnings.iter().any(|w| w.contains("CHANNEL")));
}

// ---- damaged real files ------------------------------------------------------------------

fn walking2() -> Vec<u8> {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d");
    std::fs::read(p).unwrap()
}

fn set_word(b: &mut [u8], at: usize, v: u16) {
    b[at..at + 2].copy_from_slice(&v.to_le_bytes());
}

#[test]
fn empty_and_tiny_files_are_errors() {
    for n in [0, 1, 2, 511, 512, 1023] {
        let e = read(&vec![0x50; n]).unwrap_err();
        assert!(matches!(e, C3dError::TooShort { .. }), "{n}: {e}");
    }
    assert!(matches!(
        read(&[0u8; 2048]).unwrap_err(),
        C3dError::NotC3d { .. }
    ));
}

#[test]
fn parameter_block_out_of_range() {
    for v in [0u8, 1, 255] {
        let mut b = walking2();
        b[0] = v;
        let e = read(&b).unwrap_err();
        assert!(
            matches!(
                e,
                C3dError::ParameterBlockOutOfRange { .. } | C3dError::UnknownProcessor { .. }
            ),
            "{v}: {e}"
        );
    }
}

#[test]
fn data_start_inside_header_or_past_the_end() {
    // walking2 has POINT:DATA_START; clear it so the header word is what counts.
    for v in [1u16, 2, 65535] {
        let mut b = walking2();
        set_word(&mut b, 16, v);
        let f = c3d::parse_structure(&b).unwrap();
        let e = match f.parameters.get("POINT", "DATA_START") {
            Some(p) => {
                let mut b2 = b.clone();
                let at = p.offset + 2 + p.name.len() + 2 + 2 + p.dims.len();
                set_word(&mut b2, at, v);
                read(&b2).unwrap_err()
            }
            None => read(&b).unwrap_err(),
        };
        assert!(
            matches!(
                e,
                C3dError::DataOverlapsParameters { .. } | C3dError::Truncated { .. }
            ),
            "{v}: {e}"
        );
    }
}

#[test]
fn first_frame_after_last_frame() {
    let mut b = walking2();
    set_word(&mut b, 6, 2000);
    let e = read(&b).unwrap_err();
    assert!(e.to_string().contains("first frame 2000"), "{e}");
}

#[test]
fn header_point_count_disagreeing_with_parameters() {
    for v in [0u16, 5000] {
        let mut b = walking2();
        set_word(&mut b, 2, v);
        let t = read(&b).unwrap();
        assert_eq!(t.markers.count(), 44, "POINT:USED wins");
        assert!(t.warnings.iter().any(|w| w.contains("POINT:USED")));
    }
}

#[test]
fn absurd_analog_counts_do_not_allocate() {
    let mut b = walking2();
    set_word(&mut b, 18, 65535);
    set_word(&mut b, 4, 65535);
    // ANALOG:RATE/POINT:RATE still gives 8 samples per frame: the file reads, with a warning.
    let t = read(&b).unwrap();
    assert_eq!(t.analog.as_ref().unwrap().rate_hz, 2000.0);
}

#[test]
fn header_event_block_claiming_too_many_events() {
    let mut b = walking2();
    set_word(&mut b, 298, 12345);
    set_word(&mut b, 300, 40);
    let t = read(&b).unwrap();
    assert!(t.events.len() <= 18);
}

#[test]
fn unknown_processor_byte() {
    let mut b = walking2();
    b[515] = 0x99;
    let e = read(&b).unwrap_err();
    assert_eq!(
        e,
        C3dError::UnknownProcessor {
            code: 0x99,
            offset: 515
        }
    );
}

#[test]
fn empty_parameter_section() {
    let mut b = walking2();
    b[517] = 0;
    // No parameters: the header alone describes the points; the file still reads or fails
    // clearly, without panicking.
    match read(&b) {
        Ok(t) => assert_eq!(t.frames(), 1249),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

#[test]
fn parameter_records_running_past_the_section() {
    let mut b = walking2();
    b[5902] = 0xaa;
    b[6580] = 0x88;
    if let Err(e) = read(&b) {
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn truncation_anywhere_is_an_error_never_a_shorter_trial() {
    let b = walking2();
    let full = read(&b).unwrap();
    let needed = {
        // The last byte of the last frame: everything past it is block padding.
        let f = c3d::parse_structure(&b).unwrap();
        let db = f.parameters.get("POINT", "DATA_START").unwrap().counts()[0] as usize;
        (db - 1) * 512 + full.frames() * (44 * 4 * 4 + 12 * 8 * 4)
    };
    // Every cut through the header and parameter section, then every 509th byte of the data
    // (every cut there reaches the same size check; 509 is prime to the frame size).
    let data_start = 512 * 11;
    let cuts = (0..data_start.min(b.len()))
        .chain((data_start..needed).step_by(509))
        .chain([needed - 1, b.len() / 2]);
    for cut in cuts {
        match read(&b[..cut]) {
            Err(_) => {}
            Ok(t) => panic!(
                "cut at {cut} of {} read {} frames without error",
                b.len(),
                t.frames()
            ),
        }
    }
    let t = read(&b[..needed]).unwrap();
    assert_eq!(t.frames(), 1249);
    match read(&b[..b.len() / 2]).unwrap_err() {
        C3dError::Truncated {
            complete, frames, ..
        } => {
            assert_eq!(frames, 1249);
            assert!(complete > 500 && complete < 700, "{complete}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn random_byte_flips_never_panic() {
    let base = walking2();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut errors = 0;
    for _ in 0..1500 {
        let mut b = base.clone();
        for _ in 0..(1 + next() % 3) {
            // Mostly the header and parameters (where counts live), sometimes the data.
            let at = if next() % 4 == 0 {
                next() as usize % b.len()
            } else {
                next() as usize % 12_000
            };
            b[at] = next() as u8;
        }
        if read(&b).is_err() {
            errors += 1;
        }
    }
    // Most single-byte edits of a parameter are harmless; some must be caught.
    assert!(errors > 0);
}

#[test]
fn text_in_a_binary_file_is_an_error() {
    let mut b = walking2();
    let text = b"PathFileType\t4\t(X/Y/Z)\tnot really";
    b[512 * 3..512 * 3 + text.len()].copy_from_slice(text);
    // Garbage inside the parameter section: an error or a read that stays consistent.
    if let Ok(t) = read(&b) {
        assert_eq!(t.markers.positions_m.len(), t.frames() * t.markers.count());
    }
}

/// A type-2 plate whose channels carry `offset` (N on Fz) when unloaded and the point load in
/// the second half; its moments stored `moment_factor` times the labelled N·mm.
fn checked_plate(offset_fz: f64, moment_factor: f64) -> locoproof::trial::Trial {
    let origin = DVec3::new(0.0, 0.0, -0.04);
    let ch = type2_channels(origin);
    let mut s = plate_spec(
        2,
        ch.iter().map(|&v| vec![v as f32]).collect(),
        [0.0, 0.0, 40.0],
        vec![],
    );
    // 10 analog samples: 4 unloaded (the offset alone), 6 loaded (with a sway of the load).
    s.analog = (0..6)
        .map(|j| {
            (0..10)
                .map(|i| {
                    let base = if j == 2 { offset_fz } else { 0.0 };
                    if i < 4 {
                        base as f32
                    } else {
                        let sway = 1.0 + 0.01 * i as f64;
                        let v = ch[j] * sway * if j >= 3 { moment_factor } else { 1.0 };
                        (v + base) as f32
                    }
                })
                .collect()
        })
        .collect();
    read(&write(&s)).unwrap()
}

/// Plates are checked before use: an unzeroed plate gets its unloaded level subtracted, moments
/// a thousand times their label are scaled back so that the COP lies on the plate, and a plate
/// whose COP stays off it is refused (its values not numbers); each is said in the warnings.
#[test]
fn plates_are_checked_before_use() {
    let want_cop = {
        let c = plate_case();
        c.centre + DVec3::new(c.cop_plate.x, -c.cop_plate.y, 0.0)
    };
    // The plate frame's z points down: an unloaded level of −25 N on Fz is +25 N in the lab.
    let t = checked_plate(-25.0, 1.0);
    let g = &t.ground_reactions[0];
    assert!(g.force_n[1].z.abs() < 1e-3, "unloaded {}", g.force_n[1]);
    assert!(
        (g.force_n[6].z - 700.0 * 1.06).abs() < 1e-2,
        "{}",
        g.force_n[6]
    );
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("unloaded level of 25 N")),
        "{:?}",
        t.warnings
    );
    let t = checked_plate(0.0, 1000.0);
    let g = &t.ground_reactions[0];
    assert!(
        (g.cop_m[6] - want_cop).length() < 1e-6,
        "COP {}",
        g.cop_m[6]
    );
    assert!(
        t.warnings.iter().any(|w| w.contains("scaled by 0.001")),
        "{:?}",
        t.warnings
    );
    // Moments a million times off: no factor of 1000 puts the COP on the plate.
    let t = checked_plate(0.0, 1e6);
    let g = &t.ground_reactions[0];
    assert!(g.force_n.iter().all(|f| f.is_nan()));
    assert!(
        t.warnings.iter().any(|w| w.contains("refused")),
        "{:?}",
        t.warnings
    );
}

/// A plate whose vertical force steps by more than half its largest value from one sample to the
/// next and stays there is refused: no foot loads or unloads a plate that fast (a fault of the
/// signal). c3d.org's sample14 (800 Hz): each of its three plates drops from 190–330 N to nothing
/// within one sample and comes back 40–80 ms later; gait-pig-nz's first plate, unloaded, jumps
/// to −100 N. The other plates of the repository's C3D trials have no such step, and walking2's
/// loaded plate is refused with 80 ms of its Fz cut to zero, not for a one-sample spike.
#[test]
fn plates_whose_force_steps_faster_than_a_foot_are_refused() {
    use locoproof::io::forceplate::{checked_reactions, signal_faults};
    let open = |name: &str| {
        let bytes = std::fs::read(common::data(name)).unwrap();
        read(&bytes).unwrap()
    };
    let refused = |t: &locoproof::trial::Trial, fp: &str| {
        let said = t.warnings.iter().any(|w| {
            w.starts_with(&format!("{fp}: ")) && w.contains("refused: its vertical force steps by")
        });
        let g = t.ground_reactions.iter().find(|g| g.name == fp).unwrap();
        assert_eq!(
            said,
            g.refused(),
            "{fp}: said and done agree: {:?}",
            t.warnings
        );
        said
    };
    let t = open("corpus/sample_14__sample14.c3d");
    for fp in ["fp1", "fp2", "fp3"] {
        assert!(refused(&t, fp), "sample14 {fp}: {:?}", t.warnings);
    }
    // The step's time is the trial's (its first frame is 25, at 50 Hz): fp1 falls at 0.959 s.
    assert!(
        t.warnings
            .iter()
            .any(|w| w.starts_with("fp1: ") && w.contains("at 0.959 s")),
        "{:?}",
        t.warnings
    );
    let t = open("corpus/sample_03__gait-pig-nz.c3d");
    assert!(refused(&t, "fp1"), "{:?}", t.warnings);
    assert!(
        !refused(&t, "fp2") && !refused(&t, "fp3"),
        "{:?}",
        t.warnings
    );
    for name in [
        "walking2.c3d",
        "corpus/sample_04__sub_labels.c3d",
        "corpus/sample_10__TYPE-2a.c3d",
    ] {
        let t = open(name);
        for g in &t.ground_reactions {
            assert!(!refused(&t, &g.name), "{name} {}: {:?}", g.name, t.warnings);
            assert!(
                signal_faults(g, t.vertical_axis.unit()).is_empty(),
                "{name}"
            );
        }
    }

    // walking2's fp1, its Fz channel cut to zero for 80 ms at its peak, then a one-sample spike.
    let plain = read_unchecked(&std::fs::read(common::data("walking2.c3d")).unwrap()).unwrap();
    let up = plain.vertical_axis.unit();
    let fz = plain.ground_reactions[0]
        .force_n
        .iter()
        .map(|f| f.dot(up))
        .collect::<Vec<_>>();
    let peak = (0..fz.len())
        .max_by(|&a, &b| fz[a].total_cmp(&fz[b]))
        .unwrap();
    let channel = plain.force_plates[0].channels[2];
    let opts = ReadOptions::default();
    let mut cut = plain.clone();
    let samples = &mut cut.analog.as_mut().unwrap().samples[channel];
    let rest = samples[0];
    samples[peak..peak + 160].fill(rest);
    let (g, notes) = checked_reactions(&cut, &opts);
    assert!(g[0].force_n.iter().all(|f| f.is_nan()), "{notes:?}");
    assert!(
        notes
            .iter()
            .any(|n| n.starts_with("fp1: ") && n.contains("refused: its vertical force steps by")),
        "{notes:?}"
    );
    assert!(g[1].force_n.iter().all(|f| f.is_finite()), "fp2 untouched");
    let mut spike = plain.clone();
    spike.analog.as_mut().unwrap().samples[channel][peak] = rest;
    let (g, notes) = checked_reactions(&spike, &opts);
    assert!(g[0].force_n.iter().all(|f| f.is_finite()), "{notes:?}");
    assert!(!notes.iter().any(|n| n.contains("steps by")), "{notes:?}");
}

/// A file without POINT:Y_SCREEN takes the vertical axis from its force plates' normal (plates
/// lie on the floor), and says so: c3d.org's type1, whose plate lies in the x–z plane (read as
/// Z up, its 730 N landed on the lab's Y and the walk was "neither walking nor running"). A file
/// with Y_SCREEN keeps it, silently.
#[test]
fn without_y_screen_the_plates_normal_is_vertical() {
    let open = |name: &str| read(&std::fs::read(common::data(name)).unwrap()).unwrap();
    let t = open("corpus/sample_28__type1.C3D");
    assert_eq!(t.vertical_axis, locoproof::trial::Axis::Y);
    assert!(
        t.warnings
            .iter()
            .any(|w| w == "no POINT:Y_SCREEN: the vertical axis is Y, the force plates' normal"),
        "{:?}",
        t.warnings
    );
    let up = t.vertical_axis.unit();
    let peak = t.ground_reactions[0]
        .force_n
        .iter()
        .map(|f| f.dot(up))
        .fold(0.0, f64::max);
    assert!((700.0..760.0).contains(&peak), "vertical peak {peak} N");
    let t = open("walking2.c3d");
    assert_eq!(t.vertical_axis, locoproof::trial::Axis::Z);
    assert!(!t.warnings.iter().any(|w| w.contains("Y_SCREEN")));
}

/// The margin of the plate fault check, measured: on every plate it keeps that carries a foot
/// (over 100 N) at 400 Hz or more, the largest change of the vertical force from one sample to
/// the next is at most a tenth of the plate's peak (the check refuses at half). The repository's
/// walking2, sub_labels, TYPE-2a and gait-pig-nz, and, when the corpus is on this machine, its
/// other C3D trials (today 10 trials besides walking2; Codamotion fp3 8.9 %, gait-pig-nz fp3
/// 9.6 %, the largest). Also there: Codamotion and Innovative Sports have no POINT:Y_SCREEN and plates in the x–y
/// plane: read Z up, without a warning (the plates' normal is Z).
#[test]
fn kept_plates_step_at_most_a_tenth_of_their_peak_per_sample() {
    let mut files: Vec<std::path::PathBuf> = [
        "walking2.c3d",
        "corpus/sample_04__sub_labels.c3d",
        "corpus/sample_10__TYPE-2a.c3d",
        "corpus/sample_03__gait-pig-nz.c3d",
    ]
    .iter()
    .map(|n| common::data(n))
    .collect();
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus/c3d");
    if let Ok(dir) = std::fs::read_dir(&corpus) {
        let mut more: Vec<_> = dir.flatten().map(|e| e.path()).collect();
        more.sort();
        files.extend(more);
    }
    let mut checked = 0;
    for f in &files {
        let t = read(&std::fs::read(f).unwrap()).unwrap();
        let up = t.vertical_axis.unit();
        for g in t
            .ground_reactions
            .iter()
            .filter(|g| !g.refused() && g.rate_hz >= 400.0)
        {
            let v: Vec<f64> = g.force_n.iter().map(|x| x.dot(up)).collect();
            let peak = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            if peak < 100.0 {
                continue;
            }
            let step = v
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(0.0, f64::max);
            assert!(
                step <= 0.1 * peak,
                "{} {}: a step of {step:.0} N, {:.1} % of its peak",
                f.display(),
                g.name,
                100.0 * step / peak
            );
            checked += 1;
        }
        let name = f.file_name().unwrap().to_string_lossy();
        if name.contains("Codamotion") || name.contains("Innovative") {
            assert_eq!(t.vertical_axis, locoproof::trial::Axis::Z, "{name}");
            assert!(!t.warnings.iter().any(|w| w.contains("Y_SCREEN")), "{name}");
        }
    }
    assert!(checked >= 8, "{checked} plates checked");
}

/// `analyze` says the plates the reader refused (on stderr, as `forces` does): without that line
/// sample14's report would only show feet that no plate measures.
#[test]
fn analyze_says_the_refused_plates() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .arg("analyze")
        .arg(common::data("corpus/sample_14__sample14.c3d"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    for fp in ["fp1", "fp2", "fp3"] {
        assert!(
            err.lines()
                .any(|l| l.starts_with(&format!("warning: {fp}: "))
                    && l.contains("refused: its vertical force steps by")),
            "{err}"
        );
    }
}
