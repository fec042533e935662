//! Dead plates (issue 24): a plate whose channel is saturated (held at the converter's rail, or
//! flat at its extreme) measures no foot, and no stance over it counts as measured.

mod common;

use common::data;
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, Verdict};
use locoproof::io::forceplate::{self, PlateOptions};
use locoproof::io::{self, OpenOptions};
use locoproof::trial::Trial;

fn measured_stances(a: &Analysis) -> usize {
    a.measured
        .as_ref()
        .map_or(0, |m| m.stances.iter().filter(|s| s.measured).count())
}

/// walking2 with a plate's vertical channel clipped at 70 % of its excursion under the foot (in the
/// direction it moves when loaded), as a converter clips it; `rails`: the file says the
/// converter's limits (the clip level one of them, the other as far on the other side of the
/// unloaded level), else it gives none. The ground reactions made again by the reader's checks.
fn clipped(t: &Trial, plate: usize, rails: bool) -> (Trial, Vec<String>) {
    let mut c = t.clone();
    let up = t.vertical_axis.unit();
    let ch = t.force_plates[plate].channels[2];
    let g = &t.ground_reactions[plate];
    let peak = (0..g.len())
        .max_by(|&a, &b| g.force_n[a].dot(up).total_cmp(&g.force_n[b].dot(up)))
        .unwrap();
    let analog = c.analog.as_mut().unwrap();
    let s = &mut analog.samples[ch];
    let (base, top) = (s[0], s[peak]);
    assert!(
        g.force_n[0].dot(up).abs() < 20.0,
        "unloaded at its first sample"
    );
    let level = base + 0.7 * (top - base);
    for v in s.iter_mut() {
        *v = if top > base {
            v.min(level)
        } else {
            v.max(level)
        };
    }
    let other = 2.0 * base - level;
    analog.rails = vec![None; analog.samples.len()];
    if rails {
        analog.rails[ch] = Some([level.min(other), level.max(other)]);
    }
    let (gr, notes) = forceplate::checked_reactions(&c, &PlateOptions::default());
    c.ground_reactions = gr;
    (c, notes)
}

/// The plate of walking2 that measures a stance saturated, the converter's rails given
/// and not: it is refused as saturated, the stance over it is no longer measured, and the walk is judged as before (valid). The clip level is the test's construction
/// (70 % of the excursion), not a threshold of the program.
#[test]
fn a_saturated_plate_never_counts_as_measured() {
    let t = io::open(&data("walking2.c3d"), &OpenOptions::default()).unwrap();
    let plain = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    let m0 = measured_stances(&plain);
    // The plate that measures a stance (walking2: one of its two plates does; the other's stance
    // is partly beside it).
    let stance = |a: &Analysis| -> Vec<Vec<String>> {
        a.measured
            .as_ref()
            .unwrap()
            .stances
            .iter()
            .filter(|s| s.measured)
            .map(|s| s.plates.clone())
            .collect()
    };
    let measuring = stance(&plain);
    assert!(
        m0 >= 1 && measuring.iter().all(|p| p.len() == 1),
        "{measuring:?}"
    );
    let name = measuring[0][0].clone();
    let plate = t
        .ground_reactions
        .iter()
        .position(|g| g.name == name)
        .unwrap();
    // The reader's own checks refuse none of walking2's plates as saturated (a control of the
    // construction).
    let (_, n0) = forceplate::checked_reactions(&t, &PlateOptions::default());
    assert!(
        n0.iter().all(|n| !n.contains("saturated")),
        "walking2 as read: {n0:?}"
    );
    for rails in [true, false] {
        let (c, notes_c) = clipped(&t, plate, rails);
        eprintln!("rails {rails}: {notes_c:?}");
        assert!(
            notes_c
                .iter()
                .any(|n| n.starts_with(name.as_str()) && n.contains("saturated")),
            "rails {rails}: {notes_c:?}"
        );
        assert!(
            notes_c.iter().any(|n| n.contains(if rails {
                "converter's rail"
            } else {
                "flat top"
            })),
            "{notes_c:?}"
        );
        for (k, g) in c.ground_reactions.iter().enumerate() {
            assert_eq!(g.refused(), k == plate, "{}", g.name);
        }
        let a = analysis::analyze(&c, &AnalysisOptions::default()).unwrap();
        assert_eq!(measured_stances(&a), m0 - 1, "rails {rails}");
        assert!(
            stance(&a).iter().all(|p| !p.contains(&name)),
            "{:?}",
            stance(&a)
        );
        assert_ne!(a.validation.verdict, Verdict::NotValid);
        assert_eq!(a.validation.verdict, plain.validation.verdict);
    }
}

/// No plate of the real trials here is refused as saturated unless it was refused already (a
/// signal fault) or is said saturated by its own source: walking2 and every C3D of the gait
/// corpus (out of sample: the rule was set before they were looked at for it).
#[test]
fn real_plates_are_not_taken_for_saturated() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![data("walking2.c3d")];
    let corpus = root.join("../shared/data/gait-corpus/c3d");
    let corpus = if corpus.is_dir() {
        corpus
    } else {
        root.join("tests/data/corpus")
    };
    let mut more: Vec<_> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")))
        .collect();
    more.sort();
    files.extend(more);
    let mut saturated = Vec::new();
    for f in &files {
        let Ok(t) = io::open(f, &OpenOptions::default()) else {
            continue;
        };
        for w in t.warnings.iter().filter(|w| w.contains("saturated")) {
            saturated.push(format!("{}: {w}", f.file_name().unwrap().to_string_lossy()));
        }
    }
    eprintln!("{} files; saturated: {saturated:#?}", files.len());
    assert!(saturated.is_empty(), "{saturated:#?}");
}
