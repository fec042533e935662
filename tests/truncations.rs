//! Issue 29, items 3 and 4: every reader says when a file is cut or holds more or fewer rows than
//! its header counts, and the force plates of a C3D cost memory bounded by the bytes read.
//! Real trials from tests/data are copied into a scratch folder and cut there; the C3D cases are
//! built with the tests' C3D writer (a long trial past the 16-bit frame count, 255 plates on the
//! same 6 channels).

mod common;

use std::path::{Path, PathBuf};

use common::{C3dSpec, Value};
use locoproof::io::{self, OpenOptions};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A fresh directory for one test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("locoproof-trunc-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    fn put(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn warnings(path: &Path) -> Vec<String> {
    io::open(path, &OpenOptions::default()).unwrap().warnings
}

/// The text without its last `n` lines (cut at a line boundary).
fn without_last_lines(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[..lines.len() - n].join("\n") + "\n"
}

#[test]
fn mot_and_sto_cut_at_a_line_boundary_are_warned() {
    let s = Scratch::new("mot");
    // nRows= (version-1 header) and datarows (the older one).
    for name in ["subject01_walk1_ik.mot", "std_walking2_grfs.sto"] {
        let text = std::fs::read_to_string(data(name)).unwrap();
        let whole = s.put(&format!("whole_{name}"), text.as_bytes());
        assert!(
            !warnings(&whole).iter().any(|w| w.contains("rows")),
            "{name} whole: {:?}",
            warnings(&whole)
        );
        let cut = s.put(
            &format!("cut_{name}"),
            without_last_lines(&text, 5).as_bytes(),
        );
        let w = warnings(&cut);
        assert!(
            w.iter()
                .any(|w| w.contains("declares") && w.contains("truncated")),
            "{name} cut: {w:?}"
        );
    }
}

#[test]
fn trc_cut_inside_its_last_row_or_short_of_num_frames_is_warned() {
    let s = Scratch::new("trc");
    let text = std::fs::read_to_string(data("subject01_static.trc")).unwrap();
    let whole = s.put("whole.trc", text.as_bytes());
    assert!(warnings(&whole).is_empty(), "{:?}", warnings(&whole));
    // Cut in the middle of the last row (half its bytes kept).
    let body = text.trim_end();
    let last_start = body.rfind('\n').unwrap() + 1;
    let cut_at = last_start + (body.len() - last_start) / 2;
    let inside = s.put("inside.trc", &body.as_bytes()[..cut_at]);
    let w = warnings(&inside);
    assert!(w.iter().any(|w| w.contains("last row")), "{w:?}");
    // Cut at a line boundary: fewer rows than NumFrames.
    let short = s.put("short.trc", without_last_lines(&text, 3).as_bytes());
    let w = warnings(&short);
    assert!(
        w.iter()
            .any(|w| w.contains("NumFrames") && w.contains("truncated")),
        "{w:?}"
    );
    assert!(!w.iter().any(|w| w.contains("last row")), "{w:?}");
}

/// A cut `NAME_grf.mot` beside its markers (the sample's, copied): its warning is printed by
/// `analyze` (as `survey` puts it in the row and the window in the forces' details, from the same
/// `Trial::warnings`).
#[test]
fn a_cut_grf_file_is_warned_by_analyze() {
    let s = Scratch::new("grf");
    let samples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/samples");
    let trc = s.put(
        "walk.trc",
        &std::fs::read(samples.join("subject01_walk1.trc")).unwrap(),
    );
    let text = std::fs::read_to_string(samples.join("subject01_walk1_grf.mot")).unwrap();
    s.put("walk_grf.mot", without_last_lines(&text, 40).as_bytes());
    let t = io::open_capture(&trc, None, &OpenOptions::default()).unwrap();
    assert!(
        t.ground_reactions_file.is_some(),
        "the GRF beside the markers"
    );
    let fw = t.warnings;
    assert!(
        fw.iter()
            .any(|w| w.starts_with("walk_grf.mot: ") && w.contains("declares")),
        "{fw:?}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .arg("analyze")
        .arg(&trc)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Said once, named by the file it is about (the trial carries its force file's warnings).
    let said = "warning: walk_grf.mot: the header declares";
    assert_eq!(stderr.matches("the header declares").count(), 1, "{stderr}");
    assert!(stderr.contains(said), "{stderr}");
}

fn one_marker_spec(frames: usize) -> C3dSpec {
    C3dSpec {
        rate_hz: 100.0,
        first_frame: 1,
        labels: vec!["M1".into()],
        points: (0..frames)
            .map(|f| vec![[f as f32 * 0.01, 100.0, 1000.0]])
            .collect(),
        analog_per_frame: 0,
        analog: Vec::new(),
        integer: false,
        point_scale: 0.1,
        extra: Vec::new(),
    }
}

/// ezc3d writes a long trial's header count as 65535 (16 bits) and POINT:FRAMES as −1 (65535
/// read unsigned), without the TRIAL fields: the frames past the count are read from the data's
/// length, with a warning, and the last block's zero padding is not taken for frames.
#[test]
fn c3d_frames_past_the_16_bit_count_are_read_from_the_data_length() {
    let s = Scratch::new("c3d-long");
    let frames = 70_000;
    let mut spec = one_marker_spec(frames);
    spec.extra
        .push(("POINT", "FRAMES", Value::Ints(vec![-1], vec![])));
    let mut bytes = common::write(&spec);
    bytes[8..10].copy_from_slice(&0xffffu16.to_le_bytes());
    let path = s.put("long.c3d", &bytes);
    let t = io::open(&path, &OpenOptions::default()).unwrap();
    assert_eq!(t.markers.frames, frames, "{:?}", t.warnings);
    assert!(
        t.warnings.iter().any(|w| w.contains("16-bit")),
        "{:?}",
        t.warnings
    );
    let last = t.markers.positions_m[frames - 1];
    assert!(
        (last.x - (frames - 1) as f64 * 0.01e-3).abs() < 1e-6,
        "{last}"
    );

    // Exactly 65535 frames, padded to a block: no frames added, no warning.
    let mut spec = one_marker_spec(65_535);
    spec.extra
        .push(("POINT", "FRAMES", Value::Ints(vec![-1], vec![])));
    let path = s.put("exact.c3d", &common::write(&spec));
    let t = io::open(&path, &OpenOptions::default()).unwrap();
    assert_eq!(t.markers.frames, 65_535);
    assert!(
        !t.warnings.iter().any(|w| w.contains("16-bit")),
        "{:?}",
        t.warnings
    );
}

/// 255 plates of type 2 all on the same 6 analog channels (the file took 540–583 bytes
/// of memory per byte): the plates after the first are refused as duplicates, so the ground
/// reaction samples (7 numbers each) are at most one per 6 analog channels per sample, a bound
/// by the bytes read: each analog sample takes 4 bytes of the file (float storage here).
#[test]
fn many_plates_on_the_same_channels_are_refused_as_duplicates() {
    let s = Scratch::new("plates");
    let (frames, spf, n_analog, used) = (16_000usize, 10usize, 6usize, 255usize);
    let mut spec = one_marker_spec(frames);
    spec.analog_per_frame = spf;
    spec.analog = (0..n_analog)
        .map(|c| {
            (0..frames * spf)
                .map(|i| if c == 2 { 700.0 } else { (i % 7) as f32 })
                .collect()
        })
        .collect();
    let corners: Vec<f32> = (0..used)
        .flat_map(|_| {
            [
                500.0, 300.0, 0.0, -500.0, 300.0, 0.0, -500.0, -300.0, 0.0, 500.0, -300.0, 0.0,
            ]
        })
        .collect();
    let channels: Vec<i16> = (0..used).flat_map(|_| 1..=6).collect();
    spec.extra = vec![
        (
            "FORCE_PLATFORM",
            "USED",
            Value::Ints(vec![used as i16], vec![]),
        ),
        (
            "FORCE_PLATFORM",
            "TYPE",
            Value::Ints(vec![2; used], vec![used as u8]),
        ),
        (
            "FORCE_PLATFORM",
            "CORNERS",
            Value::Floats(corners, vec![3, 4, used as u8]),
        ),
        (
            "FORCE_PLATFORM",
            "ORIGIN",
            Value::Floats([0.0, 0.0, -40.0].repeat(used), vec![3, used as u8]),
        ),
        (
            "FORCE_PLATFORM",
            "CHANNEL",
            Value::Ints(channels, vec![6, used as u8]),
        ),
    ];
    let bytes = common::write(&spec);
    // Larger than the 3.7 MB file.
    assert!(bytes.len() > 3_700_000, "{} bytes", bytes.len());
    let path = s.put("plates.c3d", &bytes);
    let t = io::open(&path, &OpenOptions::default()).unwrap();
    assert_eq!(t.force_plates.len(), 1, "{:?}", t.warnings);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("254 force plate(s)") && w.contains("duplicates")),
        "{:?}",
        t.warnings
    );
    let analog_len = t.analog.as_ref().unwrap().len();
    let plate_channels: usize = t.force_plates.iter().map(|p| p.channels.len()).sum();
    assert!(plate_channels <= n_analog);
    let gr_samples: usize = t.ground_reactions.iter().map(|g| g.force_n.len()).sum();
    assert_eq!(gr_samples, analog_len);
    // The bound: one ground-reaction sample per 6 analog channel-samples, each 4 bytes read.
    assert!(gr_samples * 6 * 4 <= bytes.len(), "{gr_samples} samples");
}
