//! Every real BVH clip gets a model (issue 23, item 4): the joints of each rig read as the hip,
//! knee, ankle, heel and toe of both legs (by name grammar and topology, `model::rig`), the
//! length unit inferred from the rest pose, and a leading T-pose frame dropped.
//!
//! The clips are those of `../shared/data/bvh-locomotion/` (CMU cgspeed and bvh11 rigs,
//! 100STYLE, an OptiTrack capture with no toe joints; see its README). When that folder is not
//! beside the repository, the repository's own `tests/data/131_01.bvh` (bvh11 names, CMU units)
//! and `tests/data/bvh/cmu_08_08_walk.bvh` (cgspeed names, a T-pose first frame) are checked.
//! What each clip should give comes from the folder's README (its units and which files begin
//! with a T-pose), not from the tool's output.

use std::path::{Path, PathBuf};

use locoproof::io::{self, OpenOptions};
use locoproof::model::pipeline::{self, ModelOptions};

/// A clip and what its README says of it: the unit, and whether frame 0 is a T-pose.
struct Clip {
    path: PathBuf,
    unit: &'static str,
    t_pose: bool,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The README's facts about a clip, by its name: CMU files in CMU units with a T-pose frame
/// (hunav and pybvh conversions), bvh11's rescaled 131_02 in metres without one, 100STYLE
/// and Adelaide in centimetres without one; the repository's 131_01 in CMU units without one.
fn facts(name: &str) -> Option<(&'static str, bool)> {
    Some(if name.starts_with("cmu_131_02") {
        ("metres", false)
    } else if name == "131_01.bvh" {
        ("CMU units", false)
    } else if name.starts_with("cmu_") {
        ("CMU units", true)
    } else if name.starts_with("100style_") || name.starts_with("adelaide_") {
        ("centimetres", false)
    } else {
        return None;
    })
}

/// The repository's own clips (checked whether or not the shared folder is there).
fn own_clips() -> Vec<PathBuf> {
    vec![
        root().join("tests/data/131_01.bvh"),
        root().join("tests/data/bvh/cmu_08_08_walk.bvh"),
    ]
}

fn clip(path: PathBuf) -> Clip {
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let (unit, t_pose) = facts(&name).unwrap_or_else(|| panic!("{name}: no facts for this clip"));
    Clip { path, unit, t_pose }
}

fn clips() -> Vec<Clip> {
    let shared = root().join("../shared/data/bvh-locomotion");
    let paths: Vec<PathBuf> = if shared.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&shared)
            .unwrap_or_else(|e| panic!("{}: {e}", shared.display()))
            .map(|e| {
                e.unwrap_or_else(|e| panic!("{}: {e}", shared.display()))
                    .path()
            })
            .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
            .collect();
        v.sort();
        assert!(
            v.len() >= 12,
            "{} BVH files in {}",
            v.len(),
            shared.display()
        );
        v
    } else {
        own_clips()
    };
    paths.into_iter().map(clip).collect()
}

fn mean_distance(a: &[glam::DVec3], b: &[glam::DVec3]) -> f64 {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(a, b)| (*a - *b).length())
        .filter(|d| d.is_finite())
        .collect();
    d.iter().sum::<f64>() / d.len().max(1) as f64
}

/// Every clip: the model is built from its joints; both legs have hip, knee, ankle, heel and
/// toe centres; the leg (hip → knee → ankle) is 0.6–1.1 m; the unit is the README's; a T-pose
/// frame 0 is dropped (and said) exactly on the clips that have one.
#[test]
fn every_clip_gets_a_model() {
    for clip in clips() {
        check(&clip);
    }
}

/// The same on the repository's own two clips (bvh11's names in CMU units; cgspeed's names
/// with a T-pose frame), so that CI without the shared folder still runs both rigs.
#[test]
fn the_repository_clips_get_a_model() {
    for path in own_clips() {
        check(&clip(path));
    }
}

fn check(clip: &Clip) {
    {
        let name = clip.path.display().to_string();
        let text_frames = frames_in_header(&clip.path);
        let t = io::open(&clip.path, &OpenOptions::default())
            .unwrap_or_else(|e| panic!("{name}: unreadable: {e}"));
        // The unit.
        let unit = t
            .warnings
            .iter()
            .find(|w| w.starts_with("BVH has no unit field"))
            .unwrap_or_else(|| panic!("{name}: no unit said"));
        assert!(
            unit.contains(&format!("read as {} (", clip.unit)),
            "{name}: {unit}"
        );
        // The T-pose frame.
        let dropped = t
            .warnings
            .iter()
            .any(|w| w.starts_with("frame 0 is a pose"));
        assert_eq!(dropped, clip.t_pose, "{name}: {:?}", t.warnings);
        assert_eq!(
            t.frames(),
            text_frames - usize::from(clip.t_pose),
            "{name}: frames"
        );
        if clip.t_pose {
            assert!(t.first_frame_time_s > 0.0, "{name}");
        }
        // The model.
        let m = pipeline::build(&t, &ModelOptions::default())
            .unwrap_or_else(|e| panic!("{name}: no model: {e}"));
        assert_eq!(m.markerset, "skeleton", "{name}");
        for side in ["l", "r"] {
            for joint in ["hip", "knee", "ankle", "heel", "toe"] {
                let c = format!("{side}_{joint}");
                let track = m
                    .centres
                    .trajectory(&c)
                    .unwrap_or_else(|| panic!("{name}: no {c}"));
                assert!(track.iter().all(|p| p.is_finite()), "{name}: {c} has gaps");
            }
            for joint in ["hip", "knee", "ankle", "toe"] {
                assert!(
                    m.notes
                        .iter()
                        .any(|n| n.starts_with(&format!("{side}_{joint}: joint "))
                            && (n.contains("by name") || n.contains("by topology"))),
                    "{name}: how {side}_{joint} was found is not said: {:?}",
                    m.notes
                );
            }
            let tr = |c: &str| m.centres.trajectory(&format!("{side}_{c}")).unwrap();
            let leg_m =
                mean_distance(tr("hip"), tr("knee")) + mean_distance(tr("knee"), tr("ankle"));
            assert!(
                (0.6..=1.1).contains(&leg_m),
                "{name}: {side} leg {leg_m:.3} m"
            );
        }
        // The brief's stature range for adults (its 1.37 m bvh11 subject is a rest-pose joint
        // span, below this estimate from the legs).
        assert!(
            (1.4..=1.9).contains(&m.body.height_m),
            "{name}: height {:.2} m",
            m.body.height_m
        );
        // The heel (no joint in a rig) is a point under the ankle, carried by its frame.
        let up = t.vertical_axis.unit();
        for side in ["l", "r"] {
            let below: f64 = {
                let a = m.centres.trajectory(&format!("{side}_ankle")).unwrap();
                let h = m.centres.trajectory(&format!("{side}_heel")).unwrap();
                a.iter().zip(h).map(|(a, h)| (*a - *h).dot(up)).sum::<f64>() / a.len() as f64
            };
            assert!(
                below > 0.0,
                "{name}: {side} heel {below:.3} m below the ankle"
            );
            assert!(
                m.notes
                    .iter()
                    .any(|n| n
                        .starts_with(&format!("{side}_heel: a rig has no heel joint: the point"))),
                "{name}"
            );
        }
        let leg = |s: &str| {
            let tr = |c: &str| m.centres.trajectory(&format!("{s}_{c}")).unwrap();
            mean_distance(tr("hip"), tr("knee")) + mean_distance(tr("knee"), tr("ankle"))
        };
        println!(
            "{}: {} | {} | height {:.3} m | legs {:.3} / {:.3} m | T-pose dropped: {dropped}",
            clip.path.file_name().unwrap().to_string_lossy(),
            clip.unit,
            unit.split("rest-pose ").nth(1).unwrap_or(""),
            m.body.height_m,
            leg("l"),
            leg("r"),
        );
    }
}

/// The `Frames:` count of a BVH file's header.
fn frames_in_header(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("Frames:"))
        .unwrap_or_else(|| panic!("{}: no Frames: line", path.display()));
    line.trim_start()["Frames:".len()..]
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("{}: {line}: {e}", path.display()))
}
