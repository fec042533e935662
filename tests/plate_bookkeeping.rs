//! Plate bookkeeping (issue 24, item 4), on walking2's two plates (fp2 under the left foot at
//! 2.25–2.76 s, fp1 under the right at 2.67–3.25 s, with 0.09 s of double support between):
//! - both plates' channels merged into one plate trodden by the left foot and then the right:
//!   each foot gets its own contact, split where the centre of pressure passes from one foot to
//!   the other, and the force of each part is the plate's whole force there;
//! - fp1 cut in two across the right foot (its heel half and its toe half, each sample's force
//!   on the half that holds the centre of pressure): the stance over two plates is measured, their
//!   sum, the same as on the whole plate, and it names both plates;
//! - the toe half reading nothing (a dead plate): the stance is not measured;
//! - both plates' series moved in time against the cameras (an analog offset): the plates are
//!   out of step with the motion, and the analysis cannot be trusted against them.

mod common;

use common::data;
use glam::DVec3;
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions};
use locoproof::io::{self, OpenOptions};
use locoproof::trial::{ForcePlate, GroundReaction, Side, Trial};

fn walking2() -> Trial {
    io::open(&data("walking2.c3d"), &OpenOptions::default()).unwrap()
}

fn analyse(t: &Trial) -> Analysis {
    analysis::analyze(t, &AnalysisOptions::default()).unwrap()
}

fn index(t: &Trial, name: &str) -> usize {
    t.ground_reactions
        .iter()
        .position(|g| g.name == name)
        .unwrap()
}

/// The lab's axis-aligned rectangle holding `corners`, as a plate's four corners.
fn rectangle(points: &[DVec3]) -> [DVec3; 4] {
    let lo = points
        .iter()
        .copied()
        .fold(DVec3::splat(f64::INFINITY), DVec3::min);
    let hi = points
        .iter()
        .copied()
        .fold(DVec3::splat(f64::NEG_INFINITY), DVec3::max);
    let z = (lo.z + hi.z) / 2.0;
    [
        DVec3::new(hi.x, hi.y, z),
        DVec3::new(lo.x, hi.y, z),
        DVec3::new(lo.x, lo.y, z),
        DVec3::new(hi.x, lo.y, z),
    ]
}

/// Two plates' series summed into one (force, the COP weighted by the vertical force, the free
/// moments added), on one plate covering both.
fn merged(t: &Trial, a: &str, b: &str) -> Trial {
    let (ia, ib) = (index(t, a), index(t, b));
    let (ga, gb) = (&t.ground_reactions[ia], &t.ground_reactions[ib]);
    assert_eq!((ga.len(), ga.rate_hz), (gb.len(), gb.rate_hz));
    let mut g = ga.clone();
    g.name = "fp_both".into();
    for i in 0..g.len() {
        let (fa, fb) = (ga.force_n[i], gb.force_n[i]);
        g.force_n[i] = fa + fb;
        let (wa, wb) = (fa.z.max(0.0), fb.z.max(0.0));
        let (ca, cb) = (ga.cop_m[i], gb.cop_m[i]);
        g.cop_m[i] = match (ca.is_finite(), cb.is_finite()) {
            (true, true) => (ca * wa + cb * wb) / (wa + wb),
            (true, false) => ca,
            (false, true) => cb,
            _ => DVec3::NAN,
        };
        let free = |v: f64| if v.is_finite() { v } else { 0.0 };
        g.free_moment_nm[i] = free(ga.free_moment_nm[i]) + free(gb.free_moment_nm[i]);
    }
    let mut p = t.force_plates[ia].clone();
    let corners: Vec<DVec3> = t.force_plates[ia]
        .corners_m
        .iter()
        .chain(&t.force_plates[ib].corners_m)
        .copied()
        .collect();
    p.corners_m = rectangle(&corners);
    let mut out = t.clone();
    out.ground_reactions = vec![g];
    out.force_plates = vec![p];
    out
}

/// fp1 cut across the foot into its heel half and its toe half, halfway between where the centre
/// of pressure starts and ends (across the direction it travels): the samples before the COP
/// crosses that line on the heel half, the rest on the toe half. `dead_toe`: the toe half reads
/// nothing.
fn cut_across_the_foot(t: &Trial, dead_toe: bool) -> Trial {
    let k = index(t, "fp1");
    let g = &t.ground_reactions[k];
    let loaded: Vec<usize> = (0..g.len()).filter(|&i| g.force_n[i].z > 20.0).collect();
    let (first, last) = (loaded[0], loaded[loaded.len() - 1]);
    let travel = g.cop_m[last] - g.cop_m[first];
    let axis = if travel.x.abs() > travel.y.abs() {
        DVec3::X
    } else {
        DVec3::Y
    };
    let sign = travel.dot(axis).signum();
    let mid = (g.cop_m[first] + g.cop_m[last]).dot(axis) / 2.0;
    let crossing = (first..=last)
        .find(|&i| g.cop_m[i].is_finite() && (g.cop_m[i].dot(axis) - mid) * sign > 0.0)
        .unwrap();
    let (mut heel, mut toe) = (g.clone(), g.clone());
    heel.name = "fp1_heel".into();
    toe.name = "fp1_toe".into();
    for i in 0..g.len() {
        let on_heel = i < crossing;
        let (this, other) = if on_heel {
            (&mut heel, &mut toe)
        } else {
            (&mut toe, &mut heel)
        };
        let _ = this;
        other.force_n[i] = DVec3::ZERO;
        other.cop_m[i] = DVec3::NAN;
        other.free_moment_nm[i] = f64::NAN;
    }
    if dead_toe {
        toe.force_n.fill(DVec3::ZERO);
        toe.cop_m.fill(DVec3::NAN);
        toe.free_moment_nm.fill(f64::NAN);
    }
    // The two halves' corners: the plate's rectangle cut at `mid` along `axis`.
    let c = t.force_plates[k].corners_m;
    let (lo, hi) = (
        c.iter().map(|p| p.dot(axis)).fold(f64::INFINITY, f64::min),
        c.iter()
            .map(|p| p.dot(axis))
            .fold(f64::NEG_INFINITY, f64::max),
    );
    let clamp_to = |a: f64, b: f64| -> [DVec3; 4] {
        let pts: Vec<DVec3> = c
            .iter()
            .map(|p| *p - axis * p.dot(axis) + axis * p.dot(axis).clamp(a, b))
            .collect();
        rectangle(&pts)
    };
    let (heel_span, toe_span) = if sign > 0.0 {
        ((lo, mid), (mid, hi))
    } else {
        ((mid, hi), (lo, mid))
    };
    let mut ph = t.force_plates[k].clone();
    ph.corners_m = clamp_to(heel_span.0, heel_span.1);
    let mut pt = t.force_plates[k].clone();
    pt.corners_m = clamp_to(toe_span.0, toe_span.1);
    let mut out = t.clone();
    let others: Vec<(GroundReaction, ForcePlate)> = (0..t.ground_reactions.len())
        .filter(|&j| j != k)
        .map(|j| (t.ground_reactions[j].clone(), t.force_plates[j].clone()))
        .collect();
    out.ground_reactions = vec![heel, toe];
    out.force_plates = vec![ph, pt];
    for (g, p) in others {
        out.ground_reactions.push(g);
        out.force_plates.push(p);
    }
    out
}

fn right_stance_on_fp1(a: &Analysis) -> &locoproof::dynamics::contacts::Stance {
    let m = a.measured.as_ref().unwrap();
    let at = |s: f64| (s * a.rate_hz).round() as usize;
    m.stances
        .iter()
        .find(|s| s.side == Side::Right && s.frames[0] <= at(2.8) && s.frames[1] >= at(3.0))
        .unwrap()
}

/// The left foot and then the right on one plate: two contacts, one per foot, split inside the
/// double support; each part's force is the plate's force there.
#[test]
fn two_feet_in_turn_on_one_plate_get_a_contact_each() {
    let t = walking2();
    let a = analyse(&merged(&t, "fp1", "fp2"));
    let m = a.measured.as_ref().unwrap();
    let sides: Vec<Option<Side>> = m.contacts.iter().map(|c| c.side).collect();
    assert_eq!(
        sides,
        vec![Some(Side::Left), Some(Side::Right)],
        "{:?}",
        m.contacts
    );
    // The split lies in the double support (the right heel strikes fp1 at 2.672 s, the left
    // toe leaves fp2 at 2.757 s).
    let split_s = m.contacts[1].start_s;
    assert!((2.672..=2.757).contains(&split_s), "split at {split_s} s");
    assert!(
        m.contacts[0].why.contains("changes foot"),
        "{}",
        m.contacts[0].why
    );
    // Outside the double support each foot has exactly the plate's force; the other foot none.
    let whole = analyse(&t);
    let w = whole.measured.as_ref().unwrap();
    let at = |s: f64| t.frame_at(s) as usize;
    for s in [2.35, 2.5, 2.62, 2.85, 3.0, 3.15] {
        let i = at(s);
        let (l, r) = (m.left[i], m.right[i]);
        let (wl, wr) = (w.left[i], w.right[i]);
        // (within 5 N: the merged plate also carries the unloaded plate's noise)
        assert!(
            (l + r - wl - wr).length() < 5.0,
            "{s} s: {l} + {r} against {wl} + {wr}"
        );
        if s < 2.672 {
            assert!(
                r.length() < 1e-9 && l.z > 300.0,
                "{s} s: left {l}, right {r}"
            );
        } else {
            assert!(
                l.length() < 1e-9 && r.z > 300.0,
                "{s} s: left {l}, right {r}"
            );
        }
    }
    // The right stance shares its plate with the left foot's last frames: not measured, said.
    let st = right_stance_on_fp1(&a);
    assert!(!st.measured, "{st:?}");
    assert_eq!(st.plates, vec!["fp_both".to_string()]);
}

/// A stance over two plates is their sum, measured, and names both; the same stance with one of
/// the two plates dead is not measured.
#[test]
fn a_stance_over_two_plates_is_their_sum_and_a_dead_plate_is_not_measured() {
    let t = walking2();
    let whole = analyse(&t);
    let st = right_stance_on_fp1(&whole);
    assert!(st.measured, "{st:?}");
    assert_eq!(st.plates, vec!["fp1".to_string()]);
    assert_eq!(st.carried_share, 1.0);

    let cut = analyse(&cut_across_the_foot(&t, false));
    let m = cut.measured.as_ref().unwrap();
    let st = right_stance_on_fp1(&cut);
    assert!(st.measured, "{st:?} {:?}", m.contacts);
    assert_eq!(
        st.plates,
        vec!["fp1_heel".to_string(), "fp1_toe".to_string()]
    );
    let w = whole.measured.as_ref().unwrap();
    for i in st.frames[0]..=st.frames[1] {
        assert!((m.right[i] - w.right[i]).length() < 1e-6, "frame {i}");
        assert_eq!(m.right_covered[i], w.right_covered[i], "frame {i}");
    }
    // The same figures: the GRF error over the measured frames is unchanged.
    let (r0, r1) = (
        whole.validation.rmse.as_ref().unwrap(),
        cut.validation.rmse.as_ref().unwrap(),
    );
    assert_eq!(format!("{r0:?}"), format!("{r1:?}"));

    let dead = analyse(&cut_across_the_foot(&t, true));
    let st = right_stance_on_fp1(&dead);
    assert!(!st.measured, "{st:?}");
    let m = dead.measured.as_ref().unwrap();
    let c = m.contacts.iter().find(|c| c.series == "fp1_heel").unwrap();
    assert!(c.why.contains("fp1_toe, which reads nothing"), "{}", c.why);
    assert!(!m.right_covered.iter().any(|&c| c), "no right frame counts");
}

/// A contact's foot given by hand (a session's `plates`, issue 27 item 3): fp1's contact, found
/// under the right foot (its measured stance), given to the left foot is the left foot's (the
/// right stance over it no longer measured); declared invalid it is no foot's, and no stance
/// over it is compared with the plates (the right foot's measured force and covered frames are
/// gone), while fp2 and the left foot are as before. A choice whose span is a few samples inside
/// the contact's still applies.
#[test]
fn a_hand_choice_changes_a_contacts_foot_and_invalid_takes_it_out_of_the_comparison() {
    use locoproof::session::{PlateAssignment, PlateChoice};
    let t = walking2();
    let auto = analyse(&t);
    let m = auto.measured.as_ref().unwrap();
    let fp1 = m
        .contacts
        .iter()
        .find(|c| c.series == "fp1")
        .unwrap()
        .clone();
    assert_eq!(fp1.side, Some(Side::Right));
    assert_eq!(fp1.auto_side, Some(Side::Right));
    assert!(fp1.choice.is_none());
    let over_fp1 = |a: &Analysis, side: Side| {
        a.measured
            .as_ref()
            .unwrap()
            .stances
            .iter()
            .filter(|s| s.side == side && s.measured && s.plates.iter().any(|p| p == "fp1"))
            .count()
    };
    assert_eq!(over_fp1(&auto, Side::Right), 1);
    let covered = |a: &Analysis, side: Side| {
        a.measured
            .as_ref()
            .unwrap()
            .covered(side)
            .iter()
            .filter(|c| **c)
            .count()
    };
    assert!(covered(&auto, Side::Right) > 50);
    let with = |foot: PlateChoice| {
        let opts = AnalysisOptions {
            plate_choices: vec![PlateAssignment {
                series: "fp1".into(),
                // A few samples inside the contact's own span.
                start_s: fp1.start_s + 0.01,
                end_s: fp1.end_s - 0.01,
                foot,
            }],
            ..Default::default()
        };
        analysis::analyze(&t, &opts).unwrap()
    };
    let contact = |a: &Analysis| {
        a.measured
            .as_ref()
            .unwrap()
            .contacts
            .iter()
            .find(|c| c.series == "fp1")
            .unwrap()
            .clone()
    };

    let left = with(PlateChoice::Left);
    let c = contact(&left);
    assert_eq!(c.side, Some(Side::Left));
    assert_eq!(
        c.auto_side,
        Some(Side::Right),
        "the automatic foot is still said"
    );
    assert_eq!(c.choice, Some(PlateChoice::Left));
    assert!(c.why.contains("set by hand"), "{}", c.why);
    assert_eq!(over_fp1(&left, Side::Right), 0);

    let invalid = with(PlateChoice::Invalid);
    let c = contact(&invalid);
    assert_eq!(c.side, None);
    assert_eq!(c.choice, Some(PlateChoice::Invalid));
    assert_eq!(over_fp1(&invalid, Side::Right), 0);
    assert_eq!(over_fp1(&invalid, Side::Left), 0);
    assert_eq!(
        covered(&invalid, Side::Right),
        0,
        "fp1 was the right foot's only plate"
    );
    let mi = invalid.measured.as_ref().unwrap();
    assert!(mi.right.iter().all(|f| *f == DVec3::ZERO));
    // fp2 under the left foot is untouched.
    assert_eq!(covered(&invalid, Side::Left), covered(&auto, Side::Left));
    assert_eq!(mi.left, m.left);
}

/// `analyze` judges a trial with the plate choices the window saved in its session, as the
/// window does: fp1's contact declared invalid in the session beside a copy of walking2 goes to
/// no foot in the command's JSON, said "set by hand"; without the session it is the right foot's.
#[test]
fn analyze_takes_the_plate_choices_of_the_session_beside_the_trial() {
    use locoproof::session::{PlateAssignment, PlateChoice, Session};
    let dir = std::env::temp_dir().join(format!("locoproof-cli-plates-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let trial = dir.join("walking2.c3d");
    std::fs::copy(data("walking2.c3d"), &trial).unwrap();
    let fp1 = |with_session: bool| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_locoproof"))
            .args(["analyze", "--summary", "--json"])
            .arg(&trial)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let contacts = doc["plates"]["contacts"].as_array().unwrap_or_else(|| {
            panic!(
                "session {with_session}: no plates.contacts in {}",
                doc["plates"]
            )
        });
        contacts
            .iter()
            .find(|c| c["series"] == "fp1")
            .unwrap()
            .clone()
    };
    let auto = fp1(false);
    assert_eq!(auto["side"], "Right", "{auto}");
    let mut session = Session::new("walking2.c3d");
    session.plates.push(PlateAssignment {
        series: "fp1".into(),
        start_s: auto["start_s"].as_f64().unwrap(),
        end_s: auto["end_s"].as_f64().unwrap(),
        foot: PlateChoice::Invalid,
    });
    let path = locoproof::session::path_beside(&trial).unwrap();
    std::fs::write(&path, session.to_json().unwrap()).unwrap();
    let chosen = fp1(true);
    assert!(chosen["side"].is_null(), "{chosen}");
    assert!(
        chosen["why"].as_str().unwrap().contains("set by hand"),
        "{chosen}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// walking2 with every plate's series moved by `shift_s` against the cameras (positive: later).
fn shifted(t: &Trial, shift_s: f64) -> Trial {
    let mut t = t.clone();
    for g in &mut t.ground_reactions {
        g.first_time_s += shift_s;
    }
    t
}

/// The plates keep time with the motion on walking2 as captured and moved by a camera frame
/// either way; moved by 0.1 s they lead or trail it, the check says which and by how much, and
/// the verdict cannot be given (the analysis cannot be trusted against them). What it finds in
/// the wild: `accuracy::the_plates_keep_time_with_the_motion_but_one`.
#[test]
fn plates_out_of_step_with_the_motion_are_not_trusted() {
    use locoproof::dynamics::analysis::{Status, Verdict};
    use locoproof::dynamics::verdict::CheckId;
    let t = walking2();
    let frame_s = 1.0 / t.point_rate_hz;
    let check = |a: &Analysis| {
        a.validation
            .checks
            .iter()
            .find(|c| c.id == CheckId::PlatesKeepTimeWithTheMotion)
            .cloned()
            .expect("the plates' timing checked")
    };
    for shift_s in [0.0, frame_s, -frame_s] {
        let a = analyse(&shifted(&t, shift_s));
        let c = check(&a);
        assert_eq!(c.status, Status::Pass, "{shift_s} s: {}", c.detail);
        // The error a lag beyond the bound leaves, as a share of the unshifted: none is better.
        assert!(c.value.unwrap() >= 0.95, "{shift_s} s: {:?}", c.value);
    }
    assert_eq!(analyse(&t).validation.verdict, Verdict::Valid);
    for (shift_s, word) in [(-0.1, "leads"), (0.1, "trails")] {
        let a = analyse(&shifted(&t, shift_s));
        let c = check(&a);
        assert_eq!(c.status, Status::Fail, "{shift_s} s: {}", c.detail);
        assert!(c.value.unwrap() < 0.5, "{shift_s} s: {:?}", c.value);
        let said = |ms: u32| {
            c.detail
                .contains(&format!("{word} the motion's by {ms} ms"))
        };
        assert!((90..=110).any(said), "{}", c.detail);
        assert_eq!(
            a.validation.verdict,
            Verdict::CannotJudge,
            "{shift_s} s: {:?}",
            a.validation.reasons
        );
    }
}
