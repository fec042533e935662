//! Real sessions (issue 24): partial observation, metadata that disagrees, gait labels that
//! agree with the events.

mod common;

use common::data;
use glam::DVec3;
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, Verdict};
use locoproof::dynamics::gait::GaitKind;
use locoproof::io::{self, OpenOptions};
use locoproof::model::body::Source;
use locoproof::trial::Trial;

fn open(name: &str) -> Trial {
    // The file alone: a C3D's own plates, no `_grf.mot` beside it.
    io::open(&data(name), &OpenOptions::default()).unwrap()
}

/// The trial's markers seen only once they cross a vertical plane (the capture volume's edge)
/// where the body's centre is `share` of the way through the trial: the subject enters the
/// volume (`entering`), or leaves it.
fn through_the_volume_edge(t: &Trial, share: f64, entering: bool) -> Trial {
    // The mean of the markers seen, per frame (walking2's subject already enters and leaves
    // its volume: frames with no marker are skipped).
    let mean = |f: usize| {
        let (mut s, mut n) = (DVec3::ZERO, 0.0);
        for k in 0..t.markers.count() {
            let p = t.markers.at(f, k);
            if p.is_finite() {
                s += p;
                n += 1.0;
            }
        }
        s / n
    };
    let seen: Vec<usize> = (0..t.frames()).filter(|&f| mean(f).is_finite()).collect();
    let (first, last) = (seen[0], seen[seen.len() - 1]);
    let dir = (mean(last) - mean(first)).normalize();
    let edge = mean(seen[(seen.len() as f64 * share) as usize]).dot(dir);
    let mut out = t.clone();
    for f in 0..t.frames() {
        for k in 0..t.markers.count() {
            let beyond = t.markers.at(f, k).dot(dir) > edge;
            if beyond != entering {
                out.markers.set(f, k, DVec3::NAN);
            }
        }
    }
    out
}

/// Markers whose label matches `pick` lost over `[from_s, to_s)`.
fn lost(t: &Trial, pick: impl Fn(&str) -> bool, from_s: f64, to_s: f64) -> Trial {
    let mut out = t.clone();
    for f in 0..t.frames() {
        let s = t.frame_time_s(f);
        if s < from_s || s >= to_s {
            continue;
        }
        for k in 0..t.markers.count() {
            if pick(&t.markers.labels[k]) {
                out.markers.set(f, k, DVec3::NAN);
            }
        }
    }
    out
}

/// No number that is not one in a check's value, bound, detail, or the verdict's reasons.
fn no_nan_in_the_verdict(a: &Analysis, what: &str) {
    let v = &a.validation;
    for c in &v.checks {
        assert!(
            c.value.is_none_or(f64::is_finite),
            "{what}: {:?} value {:?}",
            c.id,
            c.value
        );
        for text in [&c.bound, &c.detail, &c.name] {
            let low = text.to_lowercase();
            assert!(
                !low.contains("nan") && !low.contains("inf "),
                "{what}: {:?}: {text}",
                c.id
            );
        }
    }
    for r in v.reasons.iter().chain(&v.notes) {
        assert!(!r.to_lowercase().contains("nan"), "{what}: {r}");
    }
}

/// Partial observation: walking2 (whose subject enters and leaves the volume: no marker in its
/// first 2.5 s), the same walk entering later (markers appear as they cross a plane 40 % into
/// the frames that see the subject), leaving earlier (lost past a plane 55 % in), its right foot
/// lost from 2.0 to 2.4 s, and the treadmill walk with its first
/// 0.3 s unobserved. The estimated ground reaction is unknown (not a number, never 0 N) where
/// the body is not observed and known where it is; no check's value, bound or reason holds a
/// NaN; none is judged not valid.
#[test]
fn unobserved_frames_are_unknown_never_zero() {
    let w2 = open("walking2.c3d");
    let s01 = open("subject01_walk1.trc");
    let foot = |l: &str| {
        let l = l.to_ascii_uppercase();
        l.starts_with('R') && ["HEE", "TOE", "ANK", "MT"].iter().any(|k| l.contains(k))
    };
    let t0 = w2.frame_time_s(0);
    let cases = [
        ("walking2", w2.clone()),
        ("walking2 entering", through_the_volume_edge(&w2, 0.4, true)),
        (
            "walking2 leaving",
            through_the_volume_edge(&w2, 0.55, false),
        ),
        (
            "walking2 right foot lost 0.4 s",
            lost(&w2, foot, t0 + 2.0, t0 + 2.4),
        ),
        ("subject01 first 0.3 s", {
            let t0 = s01.frame_time_s(0);
            lost(&s01, |_| true, t0, t0 + 0.3)
        }),
    ];
    for (what, t) in &cases {
        let a = analysis::analyze(t, &AnalysisOptions::default()).unwrap();
        let n = a.time_s.len();
        let pelvis = a
            .model
            .centres
            .trajectory("pelvis")
            .or_else(|| a.model.centres.trajectory("l_hip"))
            .unwrap();
        let mut unknown = 0;
        for (i, p) in pelvis.iter().enumerate().take(n) {
            let total = a.estimate.left_n[i] + a.estimate.right_n[i];
            if !p.is_finite() {
                assert!(
                    !total.is_finite(),
                    "{what}: frame {i} unobserved but {total} N"
                );
                unknown += 1;
            }
            if total.is_finite() {
                assert!(
                    total.length() > 1.0
                        || a.contacts.left[i].is_none() && a.contacts.right[i].is_none(),
                    "{what}: frame {i}: {total} N with a foot down"
                );
            }
        }
        let nan = (0..n)
            .filter(|&i| !(a.estimate.left_n[i] + a.estimate.right_n[i]).is_finite())
            .count();
        eprintln!(
            "{what}: pelvis unobserved at {unknown} of {n} frames, estimate unknown at {nan}, verdict {:?} {:?}",
            a.validation.verdict, a.validation.reasons
        );
        assert!(nan >= unknown);
        if what.contains("foot lost") {
            // The foot's own centres are unknown there (beyond the 0.1 s a gap is filled): so is
            // the support.
            for i in 0..n {
                let s = a.time_s[i] - t0;
                if s > 2.12 && s < 2.28 {
                    let total = a.estimate.left_n[i] + a.estimate.right_n[i];
                    assert!(!total.is_finite(), "{what}: {s} s: {total}");
                }
            }
        }
        no_nan_in_the_verdict(&a, what);
        assert_ne!(
            a.validation.verdict,
            Verdict::NotValid,
            "{what}: {:?}",
            a.validation.reasons
        );
        let _ = serde_json::to_string(&a.validation).unwrap();
    }
}

/// A file whose mass the plates contradict by 10 % (either way): the plates' mass is used, the
/// verdict says why in its notes, and the motion is judged as with no mass in the file. Within
/// the plates' error (3 %) the file's mass is kept.
#[test]
fn a_file_mass_the_plates_contradict_is_a_note_not_a_verdict() {
    let t = open("walking2.c3d");
    let plain = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    let plates_kg = plain.plates_mass.as_ref().unwrap().mass_kg;
    assert_eq!(plain.validation.verdict, Verdict::Valid);
    for factor in [1.10, 0.90] {
        let mut wrong = t.clone();
        wrong.subject.mass_kg = Some(plates_kg * factor);
        let a = analysis::analyze(&wrong, &AnalysisOptions::default()).unwrap();
        assert_eq!(a.model.body.mass_source, Source::Plates, "× {factor}");
        assert!(
            (a.model.body.mass_kg - plates_kg).abs() < 1e-9,
            "× {factor}"
        );
        assert_eq!(a.validation.verdict, plain.validation.verdict, "× {factor}");
        assert!(
            a.validation
                .notes
                .iter()
                .any(|n| n.contains("the file's metadata is in doubt")),
            "× {factor}: {:?}",
            a.validation.notes
        );
    }
    let mut close = t.clone();
    close.subject.mass_kg = Some(plates_kg * 1.03);
    let a = analysis::analyze(&close, &AnalysisOptions::default()).unwrap();
    assert_eq!(a.model.body.mass_source, Source::File);
    assert!(a.validation.notes.iter().all(|n| !n.contains("metadata")));
}

/// A walk the feet's heights cannot label (a CMU clip: its skeleton's feet rise 50–60 mm over
/// the floor's single level, "both feet up" at 58 % of its frames) is walking when its events
/// show double support: the label agrees with the events, and the walk stays valid.
#[test]
fn a_walk_whose_events_show_double_support_is_walking() {
    let t = open("bvh/cmu_08_08_walk.bvh");
    let a = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    let g = &a.validation;
    let gait = &g.gait;
    assert_eq!(gait.kind, GaitKind::Walking, "{}", gait.why);
    assert!(
        gait.why.contains("neither walking nor running"),
        "{}",
        gait.why
    );
    assert!(
        gait.why.contains("the events put both feet down"),
        "{}",
        gait.why
    );
    assert_eq!(g.verdict, Verdict::Valid, "{:?}", g.reasons);
}

/// The trial turned by `turn_rad` in all, a share at each single support: the body pivots about
/// the stance foot (the centre of its heel and toe, which stays where it stands), smoothly
/// (sin² over the single support), so a straight walk becomes a walk along a curve with no foot
/// gliding.
fn turned(t: &Trial, a: &Analysis, turn_rad: f64) -> Trial {
    let up = t.vertical_axis.unit();
    let n = t.frames();
    let c = &a.model.centres;
    let centre = |s: &str, i: usize| -> DVec3 {
        match (
            c.get(i, &format!("{s}_heel")),
            c.get(i, &format!("{s}_toe")),
        ) {
            (Some(h), Some(t)) => (h + t) / 2.0,
            _ => DVec3::NAN,
        }
    };
    // Single-support runs inside the trial's observed frames: (foot, first, last).
    let single = |i: usize| match (a.contacts.left[i].is_some(), a.contacts.right[i].is_some()) {
        (true, false) => Some("l"),
        (false, true) => Some("r"),
        _ => None,
    };
    let mut runs: Vec<(&str, usize, usize)> = Vec::new();
    for i in 0..n {
        let s = single(i).filter(|s| centre(s, i).is_finite());
        match (runs.last_mut(), s) {
            (Some(r), Some(s)) if r.0 == s && r.2 + 1 == i => r.2 = i,
            (_, Some(s)) => runs.push((s, i, i)),
            _ => {}
        }
    }
    runs.retain(|r| r.2 > r.1 + 10 && r.1 > 0 && r.2 + 1 < n);
    let per_run = turn_rad / runs.len() as f64;
    let (mut rot, mut shift) = (glam::DQuat::IDENTITY, DVec3::ZERO);
    let mut out = t.clone();
    let mut next = 0;
    for i in 0..n {
        if let Some(&(s, a0, b0)) = runs.get(next) {
            if (a0..=b0).contains(&i) {
                let len = (b0 - a0) as f64;
                let x = |k: usize| (k - a0) as f64 / len;
                // The increment of θ(x) = per_run (x − sin(2πx)/2π), whose rate is sin²(πx).
                let theta = |x: f64| {
                    per_run
                        * (x - (2.0 * std::f64::consts::PI * x).sin()
                            / (2.0 * std::f64::consts::PI))
                };
                let d = if i == a0 {
                    0.0
                } else {
                    theta(x(i)) - theta(x(i - 1))
                };
                let pivot = rot * centre(s, i) + shift;
                let q = glam::DQuat::from_axis_angle(up, d);
                rot = q * rot;
                shift = q * (shift - pivot) + pivot;
                if i == b0 {
                    next += 1;
                }
            }
        }
        for k in 0..t.markers.count() {
            let p = t.markers.at(i, k);
            out.markers.set(i, k, rot * p + shift);
        }
    }
    out.ground_reactions.clear();
    out.force_plates.clear();
    out
}

/// Walks along a curve and back: real straight walks (plates withheld) turned by 45°, 90° and
/// 180° (a U-turn) in all, pivoting on the stance foot at each single support (2–3 per trial).
/// Every turn keeps each foot's heel strikes (the events follow the local direction of travel;
/// before, the 180° turn of gait-pig-nz lost one). The gentle curve (45°: 11–15° per step) of the
/// walks valid when straight is valid. Sharper turns of these short trials pivot 22–90° per
/// single support at full walking speed: their friction cone and fore-aft shapes may fail, which
/// is the physics speaking of the synthetic pivot, not asserted here.
#[test]
fn walks_along_a_curve_are_judged_with_their_steps() {
    let names = [
        "walking2.c3d",
        "corpus/sample_03__gait-pig-nz.c3d",
        "corpus/sample_10__TYPE-2a.c3d",
        "corpus/sample_04__sub_labels.c3d",
    ];
    let count = |x: &Analysis| {
        (
            x.events.left.heel_strike.len(),
            x.events.right.heel_strike.len(),
        )
    };
    for name in names {
        let t = open(name).without_plates();
        let straight = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
        for deg in [45.0f64, 90.0, 180.0] {
            let c = turned(&t, &straight, deg.to_radians());
            let a = analysis::analyze(&c, &AnalysisOptions::default()).unwrap();
            let v = &a.validation;
            eprintln!(
                "{name} {deg}°: {:?}, heel strikes {:?}; {:?}",
                v.verdict,
                count(&a),
                v.reasons
            );
            assert_eq!(count(&a), count(&straight), "{name} {deg}°");
            assert_eq!(v.gait.kind, GaitKind::Walking, "{name} {deg}°");
            no_nan_in_the_verdict(&a, name);
            if deg == 45.0 && straight.validation.verdict == Verdict::Valid {
                assert_eq!(v.verdict, Verdict::Valid, "{name} {deg}°: {:?}", v.reasons);
            }
        }
    }
}

/// Bouts: Hamner's treadmill run is one running bout; CMU 131_01 (a walk that starts and ends
/// standing, looked at while the bouts were built) stands at both ends and walks between;
/// walking2 straight has no turning bout, turned by 180° it has one, whose stances the
/// literature's straight-walk shapes leave alone (said in a note). The bouts reach the JSON.
#[test]
fn bouts_say_when_the_body_stands_walks_runs_and_turns() {
    use locoproof::dynamics::bouts::BoutKind;
    let run = analysis::analyze(
        &open("hamner/subject02_running.trc"),
        &AnalysisOptions::default(),
    )
    .unwrap();
    let kinds = |a: &Analysis| a.bouts.iter().map(|b| b.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&run), vec![BoutKind::Running]);
    assert_eq!(run.bouts[0].frames, [0, run.time_s.len() - 1]);

    let clip = analysis::analyze(&open("131_01.bvh"), &AnalysisOptions::default()).unwrap();
    let k = kinds(&clip);
    eprintln!(
        "131_01: {}",
        locoproof::dynamics::bouts::describe(&clip.bouts)
    );
    assert_eq!(
        (k[0], k[k.len() - 1]),
        (BoutKind::Standing, BoutKind::Standing),
        "{k:?}"
    );
    assert!(k.contains(&BoutKind::Walking), "{k:?}");
    // The bouts tile the trial.
    for w in clip.bouts.windows(2) {
        assert_eq!(w[0].frames[1] + 1, w[1].frames[0]);
    }

    let t = open("walking2.c3d").without_plates();
    let straight = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    assert!(
        !kinds(&straight).contains(&BoutKind::Turning),
        "{:?}",
        kinds(&straight)
    );
    let back = analysis::analyze(
        &turned(&t, &straight, std::f64::consts::PI),
        &AnalysisOptions::default(),
    )
    .unwrap();
    eprintln!(
        "walking2 U-turn: {} {:?} {:?}",
        locoproof::dynamics::bouts::describe(&back.bouts),
        back.validation.verdict,
        back.validation.notes
    );
    assert!(
        kinds(&back).contains(&BoutKind::Turning),
        "{:?}",
        kinds(&back)
    );
    assert!(
        back.validation
            .notes
            .iter()
            .any(|n| n.contains("not judged by the literature")),
        "{:?}",
        back.validation.notes
    );
    let json = serde_json::to_value(&back.bouts).unwrap();
    assert_eq!(json[0]["kind"], "unobserved");
}

/// Hamner's run (60 Hz) cut to frames `[f0, f1)`.
fn clip(t: &Trial, f0: usize, f1: usize) -> Trial {
    let mut c = t.clone();
    let k = c.markers.count();
    c.markers.positions_m = t.markers.positions_m[f0 * k..f1 * k].to_vec();
    c.markers.frames = f1 - f0;
    c.first_frame_time_s = t.frame_time_s(f0);
    c
}

/// The trial resampled `times` faster (Catmull–Rom between the samples: a capture at 240 Hz of
/// the same motion).
fn upsampled(t: &Trial, times: usize) -> Trial {
    let (n, k) = (t.frames(), t.markers.count());
    let m = (n - 1) * times + 1;
    let mut out = t.clone();
    out.markers.frames = m;
    out.markers.positions_m = vec![DVec3::NAN; m * k];
    out.point_rate_hz = t.point_rate_hz * times as f64;
    for j in 0..m {
        let (i, u) = (j / times, (j % times) as f64 / times as f64);
        for q in 0..k {
            let p = |f: isize| t.markers.at(f.clamp(0, n as isize - 1) as usize, q);
            let (p0, p1, p2, p3) = (
                p(i as isize - 1),
                p(i as isize),
                p(i as isize + 1),
                p(i as isize + 2),
            );
            let v = if u == 0.0 {
                p1
            } else {
                ((p1 * 2.0)
                    + (p2 - p0) * u
                    + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * u * u
                    + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * u * u * u)
                    * 0.5
            };
            out.markers.set(j, q, v);
        }
    }
    out
}

/// Running out of its usual shape: Hamner's treadmill run (plates withheld) captured at 240 Hz
/// (upsampled from its 60 Hz) is running with each foot's contacts found as at 60 Hz (± 1);
/// 0.4 s clips of it (one or two stances, flights at the ends), cut at five moments, are
/// recognised as running at four of them at least (measured: five since a foot's floor is at
/// most the other's plus the "up" height; before, the clip at 1.0 s, whose left foot never lands,
/// took a swing height for that foot's floor: both feet up at 4 % of its 24 frames, "other").
#[test]
fn runs_at_another_rate_and_in_short_clips_are_runs() {
    let t = open("hamner/subject02_running.trc").without_plates();
    let a60 = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    assert_eq!(a60.validation.gait.kind, GaitKind::Running);
    let fast = upsampled(&t, 4);
    let a240 = analysis::analyze(&fast, &AnalysisOptions::default()).unwrap();
    assert_eq!(
        a240.validation.gait.kind,
        GaitKind::Running,
        "{}",
        a240.validation.gait.why
    );
    let count = |a: &Analysis| {
        [
            a.events.left.heel_strike.len(),
            a.events.right.heel_strike.len(),
            a.events.left.toe_off.len(),
            a.events.right.toe_off.len(),
        ]
    };
    for (x, y) in count(&a60).iter().zip(count(&a240)) {
        assert!(
            x.abs_diff(y) <= 1,
            "{:?} at 60 Hz, {:?} at 240 Hz",
            count(&a60),
            count(&a240)
        );
    }
    assert_ne!(
        a240.validation.verdict,
        Verdict::NotValid,
        "{:?}",
        a240.validation.reasons
    );
    let mut runs = 0;
    for start_s in [1.0, 2.0, 3.0, 4.0, 5.0] {
        let f0 = (start_s * t.point_rate_hz) as usize;
        let c = clip(&t, f0, f0 + (0.4 * t.point_rate_hz) as usize);
        let a = analysis::analyze(&c, &AnalysisOptions::default()).unwrap();
        let g = &a.validation.gait;
        eprintln!(
            "0.4 s from {start_s} s: {:?} ({}) {:?}",
            g.kind, g.why, a.validation.verdict
        );
        no_nan_in_the_verdict(&a, "clip");
        assert_ne!(
            a.validation.verdict,
            Verdict::NotValid,
            "{start_s} s: {:?}",
            a.validation.reasons
        );
        runs += usize::from(g.kind == GaitKind::Running);
    }
    assert!(runs >= 4, "{runs} of 5 clips are runs");
}
