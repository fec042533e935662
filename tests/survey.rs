//! `survey` (issue 12): the repository's own trials through read → model → events → analysis as
//! a lab would run it, one row per file in the JSON lines and the CSV, a summary at the end.
//! Every trial here is a real recording (tests/data/README.md); what each must come out as:
//! walks and the run valid, standing trials and a too-short trial "cannot judge", the BVH on
//! uneven ground and sub_labels (its markers and plates disagree) "cannot judge", type1 valid, sample14
//! valid on its kinematics with its three plates refused, fuzzed C3D files stopped at the reader
//! with a reason, force and storage files read but "not marker trials", ground reactions beside
//! their trial not surveyed.
//! If ../shared/data/gait-corpus is present, the same is run over it: every file gets a row with
//! a verdict or the stage and reason it stopped at.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Survey {
    rows: Vec<Value>,
    csv: String,
    text: String,
}

fn survey(paths: &[PathBuf], tag: &str) -> Survey {
    let dir = std::env::temp_dir().join(format!("locoproof-survey-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (jsonl, csv) = (dir.join("rows.jsonl"), dir.join("rows.csv"));
    let out = Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .arg("survey")
        .args(paths)
        .args(["--jobs", "2", "--jsonl"])
        .arg(&jsonl)
        .arg("--csv")
        .arg(&csv)
        .output()
        .expect("run locoproof survey");
    assert!(
        out.status.success(),
        "survey failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = std::fs::read_to_string(&jsonl)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is one JSON object"))
        .collect();
    let csv = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    Survey {
        rows,
        csv,
        text: String::from_utf8(out.stdout).unwrap(),
    }
}

fn row<'a>(s: &'a Survey, ends_with: &str) -> &'a Value {
    let found: Vec<&Value> = s
        .rows
        .iter()
        .filter(|r| r["file"].as_str().unwrap().ends_with(ends_with))
        .collect();
    assert_eq!(found.len(), 1, "one row for {ends_with}");
    found[0]
}

fn verdict(r: &Value) -> &str {
    r["verdict"].as_str().unwrap_or("(none)")
}

/// The reasons of a row, joined, for messages and matches.
fn reasons(r: &Value) -> String {
    r["reasons"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(Value::as_str)
                .collect::<Vec<_>>()
                .join(" | ")
        })
        .unwrap_or_default()
}

#[test]
fn the_repositorys_trials_come_out_as_they_should() {
    let s = survey(
        &[root().join("tests/data"), root().join("assets/samples")],
        "repo",
    );
    // Every row either reached a verdict or says where it stopped and why; the files are the
    // rows of the JSON lines and of the CSV, in the same order.
    for r in &s.rows {
        let has_verdict = r["verdict"].is_string();
        let has_error = r["error"]["message"]
            .as_str()
            .is_some_and(|m| !m.is_empty());
        assert!(has_verdict != has_error, "verdict xor error: {r}");
    }
    let csv_lines: Vec<&str> = s.csv.lines().collect();
    assert!(csv_lines[0].starts_with("file,format,frames,"));
    assert_eq!(
        csv_lines.len(),
        s.rows.len() + 1,
        "a CSV header and one line per row"
    );
    for (line, r) in csv_lines[1..].iter().zip(&s.rows) {
        let file = r["file"].as_str().unwrap();
        assert!(
            line.starts_with(&format!("\"{file}\"")),
            "{line} is {file}'s"
        );
    }

    // Walks and the run: valid, on the body weight the file or the plates give.
    for name in [
        "assets/samples/subject01_walk1.trc",
        "tests/data/walking2.c3d",
        "tests/data/corpus/sample_03__gait-pig-nz.c3d",
        "tests/data/corpus/sample_10__TYPE-2a.c3d",
        "tests/data/hamner/subject02_running.trc",
    ] {
        let r = row(&s, name);
        assert_eq!(verdict(r), "valid", "{name}: {}", reasons(r));
        assert!(r["plates"].as_u64().unwrap() >= 1, "{name} has plates");
        let vertical: Vec<f64> = r["grf_rms_bw_percent"]
            .as_array()
            .expect("GRF compared")
            .iter()
            .filter_map(|f| f[0].as_f64())
            .collect();
        let total = r["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == "total_grf_vs_plates")
            .expect("the GRF checked against the plates");
        assert!(!vertical.is_empty(), "{name}: a foot compared to a plate");
        assert_eq!(total["status"], "pass", "{name}");
    }
    // gait-pig-nz's first plate, unloaded, jumps to −100 N within a sample: refused, and with
    // it gone the right foot's stance on the second plate is measured (the jump's "contact" had
    // put that plate's foot under two plates).
    let pig = row(&s, "corpus/sample_03__gait-pig-nz.c3d");
    assert_eq!(pig["plates_refused"], 1, "{pig}");
    // sample14's three plates fall to nothing within a sample mid-contact: refused, each said;
    // the trial is judged on its kinematics alone (no GRF compared), and valid.
    let child = row(&s, "corpus/sample_14__sample14.c3d");
    assert_eq!(child["plates_refused"], 3, "{child}");
    let steps = child["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| {
            w.as_str()
                .unwrap()
                .contains("refused: its vertical force steps by")
        })
        .count();
    assert_eq!(steps, 3, "{child}");
    assert!(child["vertical_ratio_median"].is_null(), "{child}");
    // Its mass then comes from its height, 1.29 m, at an adult BMI: said to be likely too high.
    assert_eq!(child["mass_source"], "estimated");
    assert!(
        child["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("most likely a child's")),
        "{child}"
    );
    assert_eq!(verdict(child), "valid", "{}", reasons(child));
    assert!(s.text.contains("plates refused by the reader's checks"));
    // Where a plate carries a foot, the estimated vertical force is the measured one within 10 %
    // (median ratio over the frames counted).
    for r in &s.rows {
        if let Some(q) = r["vertical_ratio_median"].as_f64() {
            assert!((0.9..=1.1).contains(&q), "{}: ratio {q}", r["file"]);
        }
    }
    assert!(
        row(&s, "hamner/subject02_running.trc")["gait"]
            .as_str()
            .unwrap()
            .starts_with("running"),
        "the run is recognised"
    );
    // The same capture in three encodings: the same row but for the file name.
    let intel = row(&s, "tests/data/walking2.c3d");
    for other in ["walking2_decreal.c3d", "walking2_mips.c3d"] {
        let r = row(&s, other);
        for key in [
            "frames",
            "mass_kg",
            "events",
            "grf_rms_bw_percent",
            "verdict",
        ] {
            assert_eq!(r[key], intel[key], "{other}: {key}");
        }
    }

    // Standing, and a skeleton of no gait the literature knows: judged by the laws of physics,
    // valid, with a note that says what the verdict rests on.
    for (name, why) in [
        ("tests/data/subject01_static.trc", "standing"),
        ("hamner/subject02_static.trc", "standing"),
        ("tests/data/131_01.bvh", "a skeleton's feet are joints"),
    ] {
        let r = row(&s, name);
        assert_eq!(verdict(r), "valid", "{name}: {}", reasons(r));
        let notes = r["verdict_notes"].to_string();
        assert!(
            notes.contains(why),
            "{name}: the notes say {why:?}: {notes}"
        );
    }
    // 100STYLE's run (an inertial suit): a run by its body (Cavagna's energy phase), whose one
    // complete stance needs a vertical peak of 1.66 BW, under the literature's 1.8 (slow jogging
    // peaks above 1.8 BW: Keller et al. 1996; Nilsson & Thorstensson 1989 less the estimate's
    // 0.2): not valid by that literature bound, not by a law of physics (docs/VALIDATION.md).
    let r = row(&s, "bvh/100style_neutral_fr_run.bvh");
    assert_eq!(verdict(r), "not valid", "{}", reasons(r));
    assert!(
        reasons(r).contains("one main vertical peak of running"),
        "{}",
        reasons(r)
    );
    // Too short, markers and plates that disagree: the checks cannot judge, and say why.
    for (name, why) in [
        (
            "gait10dof18musc_walk_CRLF_line_ending.trc",
            "no longer than its two trimmed ends",
        ),
        (
            "corpus/sample_04__sub_labels.c3d",
            "the analysis disagrees with the plates",
        ),
    ] {
        let r = row(&s, name);
        assert_eq!(verdict(r), "cannot judge", "{name}: {}", reasons(r));
        assert!(
            reasons(r).contains(why),
            "{name}: the reason says {why:?}: {}",
            reasons(r)
        );
    }
    // type1's lower-body set: its plates disagreed with the analysis (lateral 10.2 % BW over its
    // 10 % bound) until its head-arms-trunk swayed less than its hips (`HAT_SWAY_OF_HIPS`, set on
    // full-body captures): now valid.
    let r = row(&s, "corpus/sample_28__type1.C3D");
    assert_eq!(verdict(r), "valid", "type1: {}", reasons(r));

    // Fuzzed files stop at the reader with a message.
    for name in ["fuzz/group_id_neg128.c3d", "fuzz/param_size_overflow.c3d"] {
        let r = row(&s, name);
        assert_eq!(r["error"]["stage"], "read", "{name}: {r}");
    }
    // Force and storage files are read and said not to be marker trials.
    for name in [
        "tests/data/inverse_dynamics.sto",
        "tests/data/std_walking2_grfs.sto",
    ] {
        let r = row(&s, name);
        assert_eq!(r["error"]["stage"], "read", "{name}");
        assert!(
            r["error"]["message"]
                .as_str()
                .unwrap()
                .contains("not a marker trial"),
            "{name}: {r}"
        );
    }
    // Ground reactions beside their trial are read with it, not surveyed on their own.
    assert!(!s
        .rows
        .iter()
        .any(|r| r["file"].as_str().unwrap().ends_with("_grf.mot")));
    assert!(s
        .text
        .contains("subject01_walk1_grf.mot (ground reactions read with the trial"));
    assert!(s
        .text
        .contains("hamner/subject02_running_grf.mot (ground reactions read with the trial"));

    // The summary's count line matches the rows.
    let valid = s.rows.iter().filter(|r| verdict(r) == "valid").count();
    assert!(
        s.text.contains(&format!("{} files: ", s.rows.len())),
        "{}",
        s.text
    );
    assert!(s.text.contains(&format!("({valid} valid,")), "{}", s.text);
}

/// Over the lab corpus (c3d.org's vendor files and OpenSim's TRC test files, 24 files), when it
/// is on this machine: every file gets a row, each row a verdict or the stage it stopped at and
/// the anatomy it lacks. 19 are analysed: 14 valid (standing trials and motions of no known gait
/// judged by the laws of physics; Innovative Sports since its lower-body set's trunk stands
/// upright: its whole-body lateral force against the plates went from 10.3 to 9.0 % BW; type1
/// since that trunk also sways less than its hips, `pipeline::HAT_SWAY_OF_HIPS`: its lateral
/// force against the plates went from 10.2 to under 10 % BW), 4
/// cannot judge (each with its reason; sample21, a one-sided set, because what needs both legs
/// cannot be judged on one; walking5 with blanks, its legs modelled over 13 frames, since the
/// stance-height check looks only at the frames the model observes), and one not valid:
/// std_walking5 (a stair descent at 25 Hz with no plates: a shank changes length by 20 mm from
/// one frame to the next, in its raw markers too); the run with NaN padded by spaces, which
/// reaches the analysis through the joint centres its own motion gives (issue 25), is valid
/// (see the branch below); no trial with plates is not valid. 5 stop at the model: no pelvis, or no leg landmark. Where the plates
/// measure a stance (8 trials), the median estimated/measured vertical force is within 0.9–1.1
/// (issue 12's bound, set ahead); the plates the reader refuses are named. The counts are today's
/// outcome, asserted so that a change in any file's verdict is seen, not a bound chosen ahead.
#[test]
fn every_corpus_file_gets_a_row_and_a_reason() {
    let corpus = root().join("../shared/data/gait-corpus");
    if !corpus.is_dir() {
        eprintln!("skipped: {} is not on this machine", corpus.display());
        return;
    }
    let s = survey(std::slice::from_ref(&corpus), "corpus");
    assert_eq!(s.rows.len(), 24);
    assert_eq!(locoproof::report::survey::files(&[corpus]).0.len(), 24);
    let count = |v: &str| s.rows.iter().filter(|r| verdict(r) == v).count();
    assert_eq!(
        (count("valid"), count("cannot judge"), count("not valid")),
        (14, 4, 1),
        "{}",
        s.text
    );
    // Where a plate carries a foot, the estimated vertical force is the measured one within 10 %
    // (median ratio over the frames counted): on the 9 trials whose plates measure a stance
    // (Codamotion, Innovative Sports, gait-pig-nz, sub_labels, newwalk, TYPE-2a, TYPE-3, TYPE-4a,
    // type1; TYPE-3's since its events get the step the detector missed: `events::swings`).
    let ratios: Vec<(String, f64)> = s
        .rows
        .iter()
        .filter_map(|r| Some((r["file"].to_string(), r["vertical_ratio_median"].as_f64()?)))
        .collect();
    assert_eq!(ratios.len(), 9, "{ratios:?}");
    for (name, q) in &ratios {
        assert!((0.9..=1.1).contains(q), "{name}: ratio {q}");
    }
    // Plates refused by the reader, each with its warning: sample14's three and sample21's two
    // (their force steps within a sample), gait-pig-nz's first.
    // (The rows come in the order the files finish: sorted here.)
    let mut refused: Vec<(String, u64)> = s
        .rows
        .iter()
        .filter(|r| r["plates_refused"].as_u64() > Some(0))
        .map(|r| {
            (
                r["file"]
                    .as_str()
                    .unwrap()
                    .rsplit('/')
                    .next()
                    .unwrap()
                    .to_string(),
                r["plates_refused"].as_u64().unwrap(),
            )
        })
        .collect();
    refused.sort();
    assert_eq!(
        refused,
        [
            ("sample_03__gait-pig-nz.c3d".to_string(), 1),
            ("sample_14__sample14.c3d".to_string(), 3),
            ("sample_21__sample21.c3d".to_string(), 2)
        ],
        "{}",
        s.text
    );
    for r in &s.rows {
        let name = r["file"].as_str().unwrap();
        match r["verdict"].as_str() {
            Some("not valid") if name.ends_with("std_walking5_markers.trc") => {
                assert_eq!(r["plates"], 0);
                assert!(reasons(r).contains("bones keep their length"), "{r}");
            }
            // The run with NaN padded by spaces reaches the analysis through the joint centres
            // its motion gives (issue 25: functional centres) and is valid: its flights' mean
            // force vector is within the free fall's bound, and the frames its late toe offs
            // hold down while the foot already leaves fast are judged by neither flight nor
            // support (`verdict::physics`).
            _ if name.ends_with("dataWithNaNsWithSpaces.trc") => {
                assert_eq!(verdict(r), "valid", "{r}");
            }
            Some("not valid") => panic!("{name}: not valid: {r}"),
            Some(_) => assert!(
                verdict(r) == "valid" || !reasons(r).is_empty(),
                "{name}: cannot judge says why"
            ),
            None => {
                assert_eq!(r["error"]["stage"], "model", "{name}: {r}");
                let m = r["error"]["message"].as_str().unwrap();
                assert!(
                    m.contains("the trial lacks") || m.contains("no frame (of"),
                    "{name}: {m}"
                );
            }
        }
    }
    assert!(
        s.text.contains(
            "24 files: 19 analysed (14 valid, 1 not valid, 4 cannot judge), 5 stopped at the model"
        ),
        "{}",
        s.text
    );
}

/// The summary's two lines about the checks, over the two BVH clips in tests/data: "checks
/// failing most" lists each check that fails with the number of analysed trials it fails in,
/// and "physics: N of M analysed pass every physics check" counts the rows whose physics checks
/// all pass. Both are recomputed here from the JSON rows, not written down.
#[test]
fn the_summary_says_which_checks_fail_most_and_how_many_pass_the_physics() {
    use locoproof::dynamics::verdict::{CheckId, Family};
    use std::collections::BTreeMap;
    let s = survey(
        &[
            root().join("tests/data/131_01.bvh"),
            root().join("tests/data/bvh/cmu_08_08_walk.bvh"),
        ],
        "checks",
    );
    assert_eq!(s.rows.len(), 2, "{}", s.text);
    let analysed: Vec<&Value> = s
        .rows
        .iter()
        .filter(|r| {
            r["stages"]
                .as_array()
                .unwrap()
                .iter()
                .any(|st| st == "analysis")
        })
        .collect();
    assert!(!analysed.is_empty(), "{}", s.text);
    let checks = |r: &Value| -> Vec<(CheckId, String)> {
        r["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    CheckId::parse(c["id"].as_str().unwrap()).unwrap(),
                    c["status"].as_str().unwrap().to_string(),
                )
            })
            .collect()
    };
    let mut failing: BTreeMap<CheckId, usize> = BTreeMap::new();
    let mut pass = 0;
    for r in &analysed {
        let c = checks(r);
        let mut ids: Vec<CheckId> = c
            .iter()
            .filter(|(_, st)| st == "fail")
            .map(|(id, _)| *id)
            .collect();
        ids.dedup();
        for id in ids {
            *failing.entry(id).or_default() += 1;
        }
        let physics: Vec<&String> = c
            .iter()
            .filter(|(id, _)| id.family() == Family::Physics)
            .map(|(_, st)| st)
            .collect();
        if !physics.is_empty() && physics.iter().all(|st| *st == "pass") {
            pass += 1;
        }
    }
    let line = |prefix: &str| -> String {
        let found: Vec<&str> = s.text.lines().filter(|l| l.starts_with(prefix)).collect();
        assert_eq!(found.len(), 1, "one line {prefix:?} in\n{}", s.text);
        found[0][prefix.len()..].to_string()
    };
    let most = line("checks failing most: ");
    if failing.is_empty() {
        assert_eq!(most, "none");
    } else {
        let listed: BTreeMap<CheckId, usize> = most
            .split(", ")
            .map(|item| {
                let (id, n) = item.split_once(" (").unwrap();
                let n = n.split(' ').next().unwrap().parse().unwrap();
                (CheckId::parse(id).unwrap(), n)
            })
            .collect();
        assert_eq!(listed, failing, "{most}");
        let counts: Vec<usize> = most
            .split(", ")
            .map(|item| {
                item.split_once(" (")
                    .unwrap()
                    .1
                    .split(' ')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap()
            })
            .collect();
        assert!(
            counts.windows(2).all(|w| w[0] >= w[1]),
            "most first: {most}"
        );
    }
    let physics = line("physics: ");
    assert!(
        physics.starts_with(&format!(
            "{pass} of {} analysed pass every physics check",
            analysed.len()
        )),
        "{physics} (rows: {pass} of {})",
        analysed.len()
    );
}
