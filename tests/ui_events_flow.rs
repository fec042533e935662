#![cfg(feature = "gui")]
//! Events that flow (issue 27, item 3), driven in the window headless with egui_kittest: a
//! detector's events taken as the hand labels ("use"), one label moved a frame with Alt+Right,
//! then written into a copy of walking2.c3d with "Write events into this C3D" (its question
//! answered "Write"). The file is read back by a parameter reader written here from the C3D
//! specification (c3d.org, "The C3D File Format User Guide": the header's first word and word 9,
//! the parameter records' layout), not by `io::c3d`: its EVENT group holds the labels, its data
//! section is byte for byte the original's, and `io::c3d` reads the same points and analog
//! samples. The backup `walking2.c3d.locoproof.bak` holds the original bytes, and a second
//! write keeps a second, numbered backup.

use std::path::{Path, PathBuf};

use eframe::egui::{self, Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use locoproof::io::{self, OpenOptions};
use locoproof::session::{Foot, GaitEvent};
use locoproof::ui::state::Tool;
use locoproof::ui::App;

mod ui_common;
use ui_common::{labels, TempDir};

fn walking2_in(dir: &Path) -> PathBuf {
    copied_in(dir, "tests/data/walking2.c3d", "walking2.c3d")
}

/// The repository's file `from` copied into `dir` as `name`.
fn copied_in(dir: &Path, from: &str, name: &str) -> PathBuf {
    let to = dir.join(name);
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join(from), &to).unwrap();
    to
}

/// The window on `file` (its data folder in `dir`), on the detector panel, run once.
fn detectors_on(file: PathBuf, dir: &Path) -> Harness<'static, App> {
    let mut app = App::with_data_dir(Some(file), Some(dir.join("data")));
    app.tool = Tool::Detectors;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_eframe(move |_cc| app);
    h.run();
    h
}

/// One parameter as stored: type (-1 char, 1 byte, 2 int16, 4 float), dimensions, data bytes.
#[derive(Debug)]
struct Param {
    group: String,
    name: String,
    kind: i8,
    dims: Vec<usize>,
    data: Vec<u8>,
}

/// The parameters of an Intel C3D file (processor byte 84), read from the specification:
/// the header's byte 0 is the parameter section's first block (1-based, 512 bytes a block);
/// the section starts with 4 bytes (two reserved, the block count, the processor type), then
/// records: name length (i8, negative when locked), id (i8: negative a group, positive a
/// parameter of that group), the name, a 16-bit offset from that offset field to the next
/// record (0: the last), then for a parameter its type, dimension count, dimensions, data and
/// a description (length byte first), for a group its description.
fn read_params(b: &[u8]) -> Vec<Param> {
    let start = (usize::from(b[0]) - 1) * 512;
    assert_eq!(b[start + 3], 84, "an Intel file");
    let blocks = usize::from(b[start + 2]);
    let end = start + blocks * 512;
    let mut groups = std::collections::HashMap::new();
    let mut raw = Vec::new();
    let mut pos = start + 4;
    while pos + 2 <= end {
        let n = (b[pos] as i8).unsigned_abs() as usize;
        let id = b[pos + 1] as i8;
        if n == 0 || id == 0 {
            break;
        }
        let name = String::from_utf8(b[pos + 2..pos + 2 + n].to_vec()).unwrap();
        let link_at = pos + 2 + n;
        let link = i16::from_le_bytes([b[link_at], b[link_at + 1]]);
        let body = link_at + 2;
        if id < 0 {
            groups.insert(-id, name);
        } else {
            let kind = b[body] as i8;
            let nd = usize::from(b[body + 1]);
            let dims: Vec<usize> = b[body + 2..body + 2 + nd]
                .iter()
                .map(|&d| usize::from(d))
                .collect();
            let width = usize::from(kind.unsigned_abs());
            let count: usize = dims.iter().product();
            let at = body + 2 + nd;
            raw.push((id, name, kind, dims, b[at..at + count * width].to_vec()));
        }
        if link == 0 {
            break;
        }
        pos = link_at + link as usize;
    }
    raw.into_iter()
        .map(|(id, name, kind, dims, data)| Param {
            group: groups[&id].clone(),
            name,
            kind,
            dims,
            data,
        })
        .collect()
}

fn param<'a>(ps: &'a [Param], group: &str, name: &str) -> &'a Param {
    ps.iter()
        .find(|p| p.group == group && p.name == name)
        .unwrap_or_else(|| panic!("{group}:{name}"))
}

/// A character array's strings (the first dimension is the width), trimmed.
fn strings(p: &Param) -> Vec<String> {
    assert_eq!(p.kind, -1);
    let w = p.dims[0];
    p.data
        .chunks(w)
        .map(|c| String::from_utf8_lossy(c).trim().to_string())
        .collect()
}

fn floats(p: &Param) -> Vec<f32> {
    assert_eq!(p.kind, 4);
    p.data
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

fn int16(p: &Param) -> i16 {
    assert_eq!(p.kind, 2);
    i16::from_le_bytes([p.data[0], p.data[1]])
}

/// The data section: from header word 9's block to the end of the file.
fn data_section(b: &[u8]) -> &[u8] {
    let block = usize::from(u16::from_le_bytes([b[16], b[17]]));
    &b[(block - 1) * 512..]
}

/// The events of an EVENT group as (context, label, time s), time = minutes × 60 + seconds.
fn events_of(b: &[u8]) -> Vec<(String, String, f64)> {
    let ps = read_params(b);
    let used = usize::try_from(int16(param(&ps, "EVENT", "USED"))).unwrap();
    let contexts = strings(param(&ps, "EVENT", "CONTEXTS"));
    let labels = strings(param(&ps, "EVENT", "LABELS"));
    let times = floats(param(&ps, "EVENT", "TIMES"));
    assert_eq!(param(&ps, "EVENT", "TIMES").dims[0], 2);
    (0..used)
        .map(|i| {
            (
                contexts[i].clone(),
                labels[i].clone(),
                f64::from(times[2 * i]) * 60.0 + f64::from(times[2 * i + 1]),
            )
        })
        .collect()
}

#[test]
fn detector_events_become_labels_are_corrected_and_written_into_the_c3d() {
    let dir = TempDir::new("flow");
    let c3d = walking2_in(dir.path());
    let original = std::fs::read(&c3d).unwrap();
    let mut h = detectors_on(c3d.clone(), dir.path());
    assert!(labels(&h).is_empty(), "a fresh copy has no session");

    // "use zeni as labels": zeni's events, every one of them, as one undoable change.
    let zeni = h
        .state()
        .detectors
        .result("zeni")
        .expect("zeni ran")
        .events
        .clone();
    assert!(zeni.count() >= 4, "{zeni:?}");
    h.get_by_label("use zeni as labels").scroll_to_me();
    h.run();
    h.get_by_label("use zeni as labels").click();
    h.run();
    let taken = labels(&h);
    assert_eq!(taken, locoproof::ui::detectors::labels_of(&zeni));
    let session = locoproof::session::path_beside(&c3d).unwrap();
    let saved = locoproof::session::load(&session).unwrap().unwrap();
    assert_eq!(saved.sorted_labels(), taken, "saved at once");

    // Move the first right heel strike one frame later with Alt+Right (the nearest label).
    let rate = h
        .state()
        .shared
        .loaded
        .as_ref()
        .unwrap()
        .trial
        .point_rate_hz;
    let moved = *taken
        .iter()
        .find(|l| l.side == Foot::Right && l.event == GaitEvent::HeelStrike)
        .unwrap();
    h.state_mut().shared.seek(moved.time_s);
    h.key_press_modifiers(Modifiers::ALT, Key::ArrowRight);
    h.run();
    let mut expected = taken.clone();
    let i = expected.iter().position(|l| *l == moved).unwrap();
    expected[i].time_s += 1.0 / rate;
    let now = labels(&h);
    assert_eq!(now, expected);
    // One undo step brings it back; redo moves it again.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(labels(&h), taken);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    assert_eq!(labels(&h), expected);

    // Write into the trial's own file: the question, then "Write".
    h.state_mut().labelling.confirm_write = true;
    h.run();
    assert_eq!(
        std::fs::read(&c3d).unwrap(),
        original,
        "nothing before Write"
    );
    h.get_by_label("Write").click();
    h.run();
    assert!(
        h.state().shared.error.is_none(),
        "{:?}",
        h.state().shared.error
    );
    let backup = dir.path().join("walking2.c3d.locoproof.bak");
    assert_eq!(std::fs::read(&backup).unwrap(), original);
    let written = std::fs::read(&c3d).unwrap();
    assert_ne!(written, original);
    // For a check by another reader (ezc3d, outside the project): a copy where asked.
    if let Some(keep) = std::env::var_os("LOCOPROOF_KEEP_FLOW_C3D") {
        std::fs::write(keep, &written).unwrap();
    }

    // The EVENT group, by the reader above: the labels, Vicon's names, in time order.
    let events = events_of(&written);
    let trial0 = io::open(&c3d, &OpenOptions::default()).unwrap();
    let old_events = events_of(&original);
    // The original's events that are no foot strike or foot off are kept (walking2's EVENT
    // group is empty).
    let kept: Vec<_> = old_events
        .iter()
        .filter(|(_, l, _)| l != "Foot Strike" && l != "Foot Off")
        .collect();
    assert_eq!(events.len(), expected.len() + kept.len());
    let mut sorted = expected.clone();
    locoproof::session::sort_labels(&mut sorted);
    let mine: Vec<_> = events
        .iter()
        .filter(|(_, l, _)| l == "Foot Strike" || l == "Foot Off")
        .collect();
    assert_eq!(mine.len(), sorted.len());
    for l in &sorted {
        let (ctx, name) = (
            if l.side == Foot::Left {
                "Left"
            } else {
                "Right"
            },
            if l.event == GaitEvent::HeelStrike {
                "Foot Strike"
            } else {
                "Foot Off"
            },
        );
        // C3D stores the time as a 32-bit float: within 1 µs at a few seconds.
        assert!(
            mine.iter()
                .any(|(c, n, t)| c == ctx && n == name && (t - l.time_s).abs() < 1e-6),
            "{l:?} not in {mine:?}"
        );
    }
    // The moved label is where it was moved to, not where zeni put it.
    assert!(events
        .iter()
        .any(|(c, _, t)| c == "Right" && (t - expected[i].time_s).abs() < 1e-6));
    assert!(!events
        .iter()
        .any(|(c, n, t)| c == "Right" && n == "Foot Strike" && (t - moved.time_s).abs() < 1e-6));

    // Every point frame and analog sample unchanged: the data section's bytes, and io::c3d's
    // reading of both files.
    assert_eq!(data_section(&written), data_section(&original));
    let ps = read_params(&written);
    assert_eq!(
        i64::from(int16(param(&ps, "POINT", "DATA_START"))),
        i64::from(u16::from_le_bytes([written[16], written[17]]))
    );
    let trial1 = io::open(&c3d, &OpenOptions::default()).unwrap();
    let _ = trial0;
    let before = io::open(&backup, &OpenOptions::default()).unwrap();
    assert_eq!(trial1.markers.labels, before.markers.labels);
    assert_eq!(trial1.markers.frames, before.markers.frames);
    let same_bits = |a: &[glam::DVec3], b: &[glam::DVec3]| {
        a.len() == b.len()
            && a.iter().zip(b).all(|(x, y)| {
                x.to_array()
                    .iter()
                    .zip(y.to_array())
                    .all(|(p, q)| p.to_bits() == q.to_bits())
            })
    };
    assert!(same_bits(
        &trial1.markers.positions_m,
        &before.markers.positions_m
    ));
    let (a1, a0) = (trial1.analog.unwrap(), before.analog.unwrap());
    assert_eq!(a1.labels, a0.labels);
    assert_eq!(a1.samples.len(), a0.samples.len());
    for (x, y) in a1.samples.iter().zip(&a0.samples) {
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert_eq!(x.len(), y.len());
    }
    // io::c3d reads the same events as the reader above.
    assert_eq!(trial1.events.len(), events.len());

    // A second write keeps a second backup; the first stays as it was.
    h.state_mut().labelling.confirm_write = true;
    h.run();
    h.get_by_label("Write").click();
    h.run();
    assert_eq!(std::fs::read(&backup).unwrap(), original);
    assert_eq!(
        std::fs::read(dir.path().join("walking2.c3d.locoproof.2.bak")).unwrap(),
        written
    );
    let again = std::fs::read(&c3d).unwrap();
    assert_eq!(events_of(&again), events, "the same events again");
    assert_eq!(data_section(&again), data_section(&original));
}

/// The hand-labels reference never falls back on the file's events: with no labels it says so
/// (the file's events are a reference of their own, chosen by name).
#[test]
fn the_hand_labels_reference_is_only_the_hand_labels() {
    use locoproof::ui::detectors::Reference;
    let dir = TempDir::new("reference");
    let c3d = walking2_in(dir.path());
    let file_events =
        locoproof::events::from_labels(&io::open(&c3d, &OpenOptions::default()).unwrap().events);
    let mut h = detectors_on(c3d, dir.path());
    h.state_mut().detectors.reference = Reference::HandLabels;
    h.state_mut().detectors.invalidate();
    h.run();
    let d = &h.state().detectors;
    assert!(d.reference_events().is_none(), "no labels, no reference");
    assert!(d
        .problem
        .as_deref()
        .is_some_and(|p| p.contains("no hand labels")));
    assert!(d.result(locoproof::ui::detectors::VISUAL).is_none());
    // walking2's EVENT group is empty: no file reference either.
    assert!(file_events.is_empty());
    assert!(d.result(locoproof::ui::detectors::FILE).is_none());
}

/// The detector panel takes the plates as Table 1 does: a plate the analysis finds out of step
/// with the motion is no reference. On sub_labels (fp2 leads its markers by 117 ms) the
/// forceplate row holds fp1's right stance alone, none of fp2's left one.
#[test]
fn the_detector_panel_takes_no_plate_out_of_step() {
    let dir = TempDir::new("out-of-step");
    let c3d = copied_in(
        dir.path(),
        "tests/data/corpus/sample_04__sub_labels.c3d",
        "sub_labels.c3d",
    );
    let h = detectors_on(c3d, dir.path());
    let plates = h
        .state()
        .detectors
        .result("forceplate")
        .expect("the plates' row")
        .events
        .clone();
    assert!(
        plates.left.heel_strike.is_empty() && plates.left.toe_off.is_empty(),
        "{plates:?}"
    );
    assert_eq!(plates.right.heel_strike.len(), 1, "{plates:?}");
    // The panel says why.
    h.get_by_label_contains("forceplate: fp2 left out, out of step with the motion");
}
