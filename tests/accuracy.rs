//! Accuracy of the ground reactions estimated from the motion alone, against the plates (issue 26,
//! item 1): every trial the repository can see with plates, analysed as `analyze` does (default
//! options), and for each foot whose stances the plates measure completely
//! (`FeetGrf::left_covered` / `right_covered`, the frames `verdict::rmse` counts) the RMS of the
//! estimated minus the measured force per axis (vertical, fore-aft, lateral), % of the body
//! weight the model has. One row per foot of a trial (a trial's side: all its measured frames).
//!
//! Development trials (in sample: the defaults were made on them): subject01's treadmill walk,
//! walking2, Hamner's treadmill run. Corpus trials (`../shared/data/gait-corpus/c3d`, one file
//! per content, TYPE-4a being newwalk's bytes, and one per motion, TYPE-2a being newwalk's motion
//! with its plates stored as type 2; out of sample for everything but the regression bounds
//! below): every C3D whose plates measure a stance (11 feet of 7 trials today; the others have
//! no plates, refused plates, no model, or plates no stance is measured on).
//!
//! The table and the figures: `cargo test --test all accuracy:: -- --nocapture`; what they were
//! before and after the trunk of lower-body sets stood upright: `per_foot_grf_against_the_plates`.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use common::data;
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions};
use locoproof::dynamics::{verdict, DoubleSupport, Estimate};
use locoproof::io::{self, OpenOptions};

/// Where a trial stands for the figures: made on (development) or not seen (corpus).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sample {
    Development,
    Corpus,
}

/// One foot of one trial against its plates.
#[derive(Clone, Debug)]
struct Foot {
    trial: String,
    sample: Sample,
    side: &'static str,
    frames: usize,
    /// Vertical, fore-aft, lateral RMS, % BW.
    bw_percent: [f64; 3],
    /// Vertical RMS over single-support and over double-support frames, % BW (NaN: none).
    vertical_single_double: [f64; 2],
    /// The error this foot would keep with a perfect double support: its single-support frames'
    /// squared errors over all its frames (vertical, fore-aft, lateral RMS, % BW). There the
    /// foot's force is the whole body's, which no split of it changes.
    single_support_floor: [f64; 3],
    /// Vertical RMS of the two feet's sum against the plates' sum, over this foot's frames where
    /// every foot down is measured (the whole body's error, apart from the split), % BW.
    vertical_total: f64,
    /// Per stance the plates measure completely (heel strike to toe off by the analysis'
    /// events, as the verdict frames them): the fore-aft check's statistic
    /// (`verdict::fore_aft_ratio`) on the estimate less the same on the plates.
    fore_ratio_errors: Vec<f64>,
}

/// The trials to measure: name, sample, the capture and its force file (None: the capture's own
/// or the one beside it, as `analyze` finds it).
fn trials() -> Vec<(String, Sample, PathBuf, Option<PathBuf>)> {
    let mut out = vec![
        (
            "subject01_walk1".to_string(),
            Sample::Development,
            data("subject01_walk1.trc"),
            Some(data("subject01_walk1_grf.mot")),
        ),
        (
            "walking2".to_string(),
            Sample::Development,
            data("walking2.c3d"),
            None,
        ),
        (
            "hamner_run".to_string(),
            Sample::Development,
            data("hamner/subject02_running.trc"),
            None,
        ),
    ];
    let corpus =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus/MANIFEST.tsv");
    let Ok(manifest) = std::fs::read_to_string(&corpus) else {
        eprintln!(
            "corpus skipped: {} is not on this machine",
            corpus.display()
        );
        return out;
    };
    let mut seen = std::collections::HashSet::new();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        let (Some(file), Some(sha)) = (cols.first(), cols.last()) else {
            continue;
        };
        let lower = file.to_lowercase();
        if !lower.ends_with(".c3d") || !seen.insert(sha.to_string()) {
            continue;
        }
        let path = corpus.with_file_name("c3d").join(file);
        out.push((file.to_string(), Sample::Corpus, path, None));
    }
    out
}

/// RMS of a sum of squares over `n` (NaN when none).
fn rms(sum_sq: f64, n: usize) -> f64 {
    if n == 0 {
        f64::NAN
    } else {
        (sum_sq / n as f64).sqrt()
    }
}

/// The feet of one analysed trial that its plates measure, by the estimate `est` (the
/// analysis' own, or one of its other double-support methods).
fn feet_of(name: &str, sample: Sample, a: &Analysis, est: &Estimate) -> Vec<Foot> {
    let Some(m) = a.measured.as_ref() else {
        return Vec::new();
    };
    let bw = a.body_weight_n;
    let (up, prog) = (a.up, a.progression);
    let mut out = Vec::new();
    for (side, e, me, cov, ev) in [
        (
            "left",
            &est.left_n,
            &m.left,
            &m.left_covered,
            &a.events.left,
        ),
        (
            "right",
            &est.right_n,
            &m.right,
            &m.right_covered,
            &a.events.right,
        ),
    ] {
        let (mut acc, mut floor, mut n) = ([0.0; 3], [0.0; 3], 0usize);
        let (mut sd, mut nsd) = ([0.0; 2], [0usize; 2]);
        let (mut tot, mut ntot) = (0.0, 0usize);
        for i in 0..e.len().min(a.right.len()) {
            let z = a.right[i];
            if !(cov[i] && z.is_finite() && e[i].is_finite() && me[i].is_finite()) {
                continue;
            }
            let d = e[i] - me[i];
            for (c, axis) in [up, prog, z].iter().enumerate() {
                acc[c] += d.dot(*axis).powi(2);
            }
            n += 1;
            let k = usize::from(est.double_support[i]);
            if k == 0 {
                for (c, axis) in [up, prog, z].iter().enumerate() {
                    floor[c] += d.dot(*axis).powi(2);
                }
            }
            sd[k] += d.dot(up).powi(2);
            nsd[k] += 1;
            if m.all_measured(&a.contacts, i) {
                let te = est.left_n[i] + est.right_n[i];
                let tm = m.left[i] + m.right[i];
                if te.is_finite() && tm.is_finite() {
                    tot += (te - tm).dot(up).powi(2);
                    ntot += 1;
                }
            }
        }
        if n == 0 {
            continue;
        }
        out.push(Foot {
            trial: name.to_string(),
            sample,
            side,
            frames: n,
            bw_percent: acc.map(|s| rms(s, n) / bw * 100.0),
            vertical_single_double: [0, 1].map(|k| rms(sd[k], nsd[k]) / bw * 100.0),
            single_support_floor: floor.map(|s| rms(s, n) / bw * 100.0),
            vertical_total: rms(tot, ntot) / bw * 100.0,
            fore_ratio_errors: fore_ratio_errors(a, e, me, cov, ev),
        });
    }
    out
}

/// The fore-aft check's statistic on the estimate `e` less the plates' `me`, per stance of the
/// foot with events `ev` that the plates measure completely (`cov` over all its frames).
fn fore_ratio_errors(
    a: &Analysis,
    e: &[glam::DVec3],
    me: &[glam::DVec3],
    cov: &[bool],
    ev: &locoproof::events::FootEvents,
) -> Vec<f64> {
    let frame = |t: f64| a.time_s.partition_point(|&x| x < t);
    let ratio = |g: &[glam::DVec3], fa: usize, fb: usize| {
        verdict::fore_aft_ratio(g, a.up, &a.right, a.progression, fa, fb)
    };
    let mut out = Vec::new();
    for &hs in &ev.heel_strike {
        let Some(&to) = ev.toe_off.iter().find(|&&t| t > hs) else {
            continue;
        };
        let (fa, fb) = (frame(hs), frame(to).min(e.len()));
        if fb > fa + 4 && cov[fa..fb].iter().all(|&c| c) {
            out.push(ratio(e, fa, fb) - ratio(me, fa, fb));
        }
    }
    out
}

/// A motion's identity: its frame count and the bits of the sum of its markers' coordinates.
fn fingerprint(t: &locoproof::trial::Trial) -> (usize, u64) {
    let sum: f64 = t
        .markers
        .positions_m
        .iter()
        .filter(|p| p.is_finite())
        .map(|p| p.x + p.y + p.z)
        .sum();
    (t.frames(), sum.to_bits())
}

/// Every measured foot of every trial by the analysis' default double support, analysed once
/// for the tests of this file.
fn feet() -> &'static [Foot] {
    by_method(AnalysisOptions::default().double_support)
}

/// The feet by the `smooth` double support (the analysis computes every method where plates
/// measure the trial; the single supports are the same).
fn smooth_feet() -> &'static [Foot] {
    by_method(DoubleSupport::Smooth)
}

/// The same feet by the `blend` double support.
fn blended_feet() -> &'static [Foot] {
    by_method(DoubleSupport::Blend)
}

/// The double supports the analysis computes where plates measure a trial.
const METHODS: [DoubleSupport; 5] = DoubleSupport::ALL;

fn by_method(method: DoubleSupport) -> &'static [Foot] {
    let k = METHODS.iter().position(|m| *m == method).unwrap();
    &every_method()[k]
}

/// The feet by each of [`METHODS`], in that order.
fn every_method() -> &'static [Vec<Foot>; 5] {
    static FEET: OnceLock<[Vec<Foot>; 5]> = OnceLock::new();
    FEET.get_or_init(|| {
        let mut out: [Vec<Foot>; 5] = Default::default();
        each_analysed_trial(|name, sample, a| {
            for (method, feet) in METHODS.iter().zip(out.iter_mut()) {
                if let Some(e) = a.estimate_by(*method) {
                    feet.extend(feet_of(name, sample, a, e));
                }
            }
        });
        for (method, feet) in METHODS.iter().zip(&out) {
            println!("by the {method:?} double support:");
            print_table(feet);
        }
        out
    })
}

/// Every trial of [`trials`] analysed as `analyze` does, each motion once (TYPE-2a is newwalk
/// with its plates stored as type 2: counted once), given to `f`; what is not read or not
/// analysed is said on stderr.
fn each_analysed_trial(mut f: impl FnMut(&str, Sample, &Analysis)) {
    let mut motions = std::collections::HashSet::new();
    for (name, sample, path, grf) in trials() {
        let t = match io::open_capture(&path, grf.as_deref(), &OpenOptions::default()) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{name}: not read ({e})");
                continue;
            }
        };
        if !motions.insert(fingerprint(&t)) {
            eprintln!("{name}: the motion of an earlier trial, not counted again");
            continue;
        }
        match analysis::analyze(&t, &AnalysisOptions::default()) {
            Ok(a) => f(&name, sample, &a),
            Err(e) => eprintln!("{name}: not analysed ({e})"),
        }
    }
}

/// The `p`-th percentile (0–100) of `v`, by linear interpolation between order statistics.
fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let x = p / 100.0 * (s.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    s[lo] + (s[hi] - s[lo]) * (x - lo as f64)
}

/// Median and 90th percentile per axis (vertical, fore-aft, lateral) of `feet`, % BW.
fn summary(feet: &[&Foot]) -> [[f64; 2]; 3] {
    [0, 1, 2].map(|c| {
        let v: Vec<f64> = feet.iter().map(|f| f.bw_percent[c]).collect();
        [percentile(&v, 50.0), percentile(&v, 90.0)]
    })
}

fn of(feet: &[Foot], sample: Sample) -> Vec<&Foot> {
    feet.iter().filter(|f| f.sample == sample).collect()
}

fn print_table(feet: &[Foot]) {
    eprintln!(
        "{:<58} {:>5} {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6}",
        "trial", "side", "frames", "v", "ap", "ml", "v 1sup", "v 2sup", "v sum"
    );
    for f in feet {
        let tag = if f.sample == Sample::Development {
            " (dev)"
        } else {
            ""
        };
        eprintln!(
            "{:<58} {:>5} {:>6} {:>6.1} {:>6.1} {:>6.1} | {:>6.1} {:>6.1} {:>6.1}",
            format!("{}{tag}", f.trial),
            f.side,
            f.frames,
            f.bw_percent[0],
            f.bw_percent[1],
            f.bw_percent[2],
            f.vertical_single_double[0],
            f.vertical_single_double[1],
            f.vertical_total
        );
    }
    for (label, sample) in [
        ("development (in sample)", Sample::Development),
        ("corpus (out of sample)", Sample::Corpus),
    ] {
        let s = of(feet, sample);
        let [v, ap, ml] = summary(&s);
        eprintln!(
            "{label}: {} feet; median v {:.1} ap {:.1} ml {:.1} % BW; p90 v {:.1} ap {:.1} ml {:.1}",
            s.len(),
            v[0],
            ap[0],
            ml[0],
            v[1],
            ap[1],
            ml[1]
        );
    }
}

/// The per-foot GRF of every visible trial against its plates, by the default double support
/// (`blend` since 2026-12-25), with regression bounds a little above what this harness measures
/// (in sample for the harness: set on these very figures, to see a change, not to judge the
/// method; the issue's goals are in `per_foot_grf_meets_the_issues_goals`). Figures, % BW,
/// median / 90th percentile over feet:
///
/// | trials | feet | vertical | fore-aft | lateral |
/// | --- | --- | --- | --- | --- |
/// | development (in sample), `smooth` | 5 | 7.1 / 10.1 | 5.6 / 8.5 | 2.8 / 3.7 |
/// | development (in sample), `blend` | 5 | 6.2 / 10.1 | 5.6 / 8.5 | 2.8 / 3.7 |
/// | corpus (out of sample), trunk riding on the pelvis, `smooth` | 10 | 12.4 / 17.0 | 5.7 / 6.9 | 6.7 / 9.8 |
/// | corpus, trunk upright above the hips, `smooth` | 11 | 11.9 / 18.6 | 5.6 / 6.2 | 5.7 / 7.5 |
/// | corpus, `blend` (chosen on these feet: in sample for that choice) | 11 | 9.4 / 14.7 | 5.6 / 6.2 | 5.7 / 7.5 |
/// | corpus, `blend`, the head-arms-trunk low-passed sideways | 11 | 9.4 / 14.7 | 5.6 / 6.2 | 3.0 / 4.4 |
/// | development, `pivot` (its height chosen leave-one-lab-out on these and the corpus') | 5 | 6.2 / 10.1 | 4.5 / 8.5 | 2.8 / 3.7 |
/// | corpus, `pivot` | 11 | 9.4 / 14.7 | 5.2 / 6.2 | 3.0 / 4.4 |
///
/// Development: subject01 2.6 vertical (the issue's "2–3 %"), walking2 6.2, Hamner's run
/// 8.9–11.1 (no double support: its whole-body error). Corpus feet: Codamotion (2), Innovative
/// Sports (2), gait-pig-nz, sub_labels (2), newwalk (2), TYPE-3, type1. Over the corpus the
/// vertical error is still mostly the double support's (8.6–27 % BW over those frames against
/// 5–16 in single support), and the sum of the feet errs by 3–9.5 % BW, 24–27 on sub_labels,
/// whose markers and plates disagree.
#[test]
fn per_foot_grf_against_the_plates() {
    let feet = feet();
    let dev = of(feet, Sample::Development);
    // subject01's two feet, walking2's right, Hamner's two.
    assert_eq!(dev.len(), 5, "{dev:?}");
    let [v, ap, ml] = summary(&dev);
    // Fore-aft 5.6 by `blend`, 4.5 by `pivot` (the bound lowered from 6.0).
    assert!(
        v[0] < 6.6 && ap[0] < 4.9 && ml[0] < 3.2,
        "{v:?} {ap:?} {ml:?}"
    );
    assert!(v[1] < 10.5, "{v:?}");
    let corpus = of(feet, Sample::Corpus);
    if corpus.is_empty() {
        return;
    }
    let [v, ap, ml] = summary(&corpus);
    assert!(corpus.len() >= 10, "{corpus:?}");
    // A little above today's 9.4 / 5.6 / 3.0 and 14.7 by `blend` (in sample for the bounds: set
    // after measuring). By `smooth`, the default until 2026-12-25: 11.9 / 5.6 / 5.7 and 18.6,
    // raised from 12.0 / 5.8 / 6.0 and 18.0 when TYPE-3's left foot joined the set (18.6 / 7.5 /
    // 8.4, its events given the step their detector missed, `events::swings`); the lateral bound
    // lowered from 6.5 when a lower-body set's head-arms-trunk swayed less than its hips
    // (`pipeline::HAT_SWAY_OF_HIPS`, set on full-body captures): 6.1 → 5.7, p90 9.1 → 7.5; and
    // to 3.2 when it followed the hips low-passed sideways (`pipeline::HAT_LATERAL_CUTOFF_HZ`,
    // chosen on the plates leave-one-lab-out): 5.7 → 3.0 (2.96), p90 7.5 → 4.4; the fore-aft
    // bound lowered from 5.8 when double support's fore-aft forces pointed at the virtual pivot
    // (`pivot`, its height chosen leave-one-lab-out): 5.6 → 5.2, p90 6.2 → 6.2.
    assert!(
        v[0] < 9.8 && ap[0] < 5.5 && ml[0] < 3.2,
        "{v:?} {ap:?} {ml:?}"
    );
    assert!(v[1] < 15.2, "{v:?}");
    // The lateral 90th percentile VALIDATION quotes, 4.4 (set after measuring).
    assert!(ml[1] < 4.8, "{ml:?}");
}

/// Issue 26's lateral goal on the corpus: median ≤ 3 % BW (2.96 since 2026-12-25, 11 feet of 7
/// trials; the cut-off it rests on chosen leave-one-lab-out,
/// `the_head_arms_trunk_sways_as_the_hips_low_passed`).
#[test]
fn per_foot_grf_meets_the_lateral_goal() {
    let corpus = of(feet(), Sample::Corpus);
    if corpus.is_empty() {
        eprintln!("the corpus is not on this machine");
        return;
    }
    let [_, _, ml] = summary(&corpus);
    println!("corpus median lateral {:.2} % BW", ml[0]);
    assert!(ml[0] <= 3.0, "median lateral {:.1} % BW", ml[0]);
}

/// Issue 26's goals on the corpus (out of sample): median vertical ≤ 5 % BW, fore-aft ≤ 4,
/// lateral ≤ 3, 90th percentile vertical ≤ 8. Ignored until they are met (the lateral one is,
/// `per_foot_grf_meets_the_lateral_goal`).
#[test]
#[ignore]
fn per_foot_grf_meets_the_issues_goals() {
    let feet = feet();
    let corpus = of(feet, Sample::Corpus);
    assert!(!corpus.is_empty(), "the corpus is not on this machine");
    let [v, ap, ml] = summary(&corpus);
    assert!(v[0] <= 5.0, "median vertical {:.1} % BW", v[0]);
    assert!(ap[0] <= 4.0, "median fore-aft {:.1} % BW", ap[0]);
    eprintln!("median lateral {:.3}", ml[0]);
    assert!(ml[0] <= 3.0, "median lateral {:.1} % BW", ml[0]);
    assert!(v[1] <= 8.0, "90th percentile vertical {:.1} % BW", v[1]);
}

/// What a perfect double support would leave (issue 26's GRF goals): in single support a foot's
/// force is the whole body's (its m·a from the markers), the same by every method, so were every
/// double-support frame exact each corpus foot would keep its single-support frames' error (their
/// squared errors over all its frames). Measured 2026-12-25 over the 11 corpus feet (out of
/// sample: the floor does not depend on the split): vertical median 5.02 % BW, 90th percentile
/// 11.4 (sub_labels 11.4 / 11.6, type1 8.0), fore-aft median 3.1, against the goals 5, 8 and 4;
/// by every frame the estimate errs 9.4, 14.7 and 5.2. So the vertical 90th percentile is out of
/// reach of any double support (only a better whole-body force in single support can lower it),
/// the vertical median sits at the goal, and the fore-aft goal is within reach of a better double
/// support: most of both medians' error is in double support. Asserted (bounds set after
/// measuring): p90 vertical floor > 8, median vertical floor within 4.5–5.5, median fore-aft
/// floor < 4; the floor the same by every method.
#[test]
fn what_a_perfect_double_support_would_leave() {
    let corpus = of(feet(), Sample::Corpus);
    if corpus.is_empty() {
        eprintln!("the corpus is not on this machine");
        return;
    }
    for f in &corpus {
        eprintln!(
            "{:58} {:5} floor v {:5.1} ap {:5.1} ml {:5.1} | every frame v {:5.1} ap {:5.1}",
            f.trial,
            f.side,
            f.single_support_floor[0],
            f.single_support_floor[1],
            f.single_support_floor[2],
            f.bw_percent[0],
            f.bw_percent[1]
        );
    }
    let axis =
        |c: usize| -> Vec<f64> { corpus.iter().map(|f| f.single_support_floor[c]).collect() };
    let (v, ap) = (axis(0), axis(1));
    let (v50, v90, ap50) = (
        percentile(&v, 50.0),
        percentile(&v, 90.0),
        percentile(&ap, 50.0),
    );
    eprintln!(
        "corpus floor: vertical median {v50:.2}, p90 {v90:.2}; fore-aft median {ap50:.2} % BW"
    );
    assert!(v90 > 8.0, "vertical p90 floor {v90:.2}");
    assert!((4.5..5.5).contains(&v50), "vertical median floor {v50:.2}");
    assert!(ap50 < 4.0, "fore-aft median floor {ap50:.2}");
    for m in METHODS {
        let other = of(by_method(m), Sample::Corpus);
        assert_eq!(other.len(), corpus.len(), "{m:?}");
        for (a, b) in other.iter().zip(&corpus) {
            for c in 0..3 {
                assert!(
                    (a.single_support_floor[c] - b.single_support_floor[c]).abs() < 1e-9,
                    "{m:?} {} {}",
                    a.trial,
                    a.side
                );
            }
        }
    }
}

/// The `blend` double support (the default since 2026-12-25) against `smooth` (the default
/// before), the same feet: the vertical error falls on the corpus and on the development trials;
/// the horizontal errors are `smooth`'s. In sample: `blend` was made and chosen on these feet (its equal weight the first
/// tried; the horizontal forces kept `smooth`'s after the corpus' fore-aft and lateral errors
/// rose with the lever rule's, 5.6 → 6.1, 5.7 → 6.0; a weight chosen leave-one-lab-out over a
/// grid gives the corpus 9.9 / 16.4, measured once). Measured 2026-12-24: corpus median vertical
/// 11.9 → 9.4 % BW, 90th percentile 18.6 → 14.7; development median 7.1 → 6.2. The bounds a
/// little above (set after measuring).
#[test]
fn the_blended_double_support_errs_less_vertically() {
    let (smooth, blend) = (smooth_feet(), blended_feet());
    assert_eq!(smooth.len(), blend.len());
    for sample in [Sample::Development, Sample::Corpus] {
        let (s, b) = (of(smooth, sample), of(blend, sample));
        if s.is_empty() {
            continue;
        }
        let ([sv, sap, sml], [bv, bap, bml]) = (summary(&s), summary(&b));
        println!("{sample:?}: smooth {sv:?} blend {bv:?} (% BW, median and p90)");
        assert!(
            bv[0] < sv[0] && bv[1] <= sv[1],
            "{sample:?}: {bv:?} against {sv:?}"
        );
        assert!(
            (bap[0] - sap[0]).abs() < 1e-9 && (bml[0] - sml[0]).abs() < 1e-9,
            "{sample:?}: the horizontal forces are smooth's"
        );
        let bound = match sample {
            Sample::Development => [6.6, 10.5],
            Sample::Corpus => [9.8, 15.2],
        };
        assert!(bv[0] < bound[0] && bv[1] < bound[1], "{sample:?}: {bv:?}");
    }
}

/// The fore-aft range check's tolerance (`verdict::FORE_AFT_TOLERANCE_RATIO`) covers the
/// estimate's error of the check's statistic on every stance the plates measure completely, by
/// `smooth`, by `blend` and by `pivot`. Measured 2026-12-25 over 42 stances (13 of 7 corpus trials, 29 of the
/// development trials; 43 and 30 since a treadmill stance of Hamner's went to its foot, the range
/// unchanged): −0.120 (Codamotion's right stance at frame 71; Hamner's run) to +0.060
/// (gait-pig-nz), `smooth` and `blend` within 0.02 of each other on every stance; the tolerance
/// is the worst with a hundredth's margin (in sample: read off these figures). `pivot` (the
/// default since, the same day) runs −0.120 to +0.1125 (gait-pig-nz's right stance, +0.059 by
/// `blend`): inside, with less margin; the tolerance was not changed for it.
#[test]
fn the_fore_aft_tolerance_covers_the_estimates_error() {
    let tol = verdict::FORE_AFT_TOLERANCE_RATIO;
    for (label, feet) in [
        ("smooth", smooth_feet()),
        ("blend", blended_feet()),
        ("pivot", by_method(DoubleSupport::Pivot)),
    ] {
        let mut errors: Vec<(f64, String)> = Vec::new();
        for f in feet {
            for &e in &f.fore_ratio_errors {
                errors.push((e, format!("{} {}", f.trial, f.side)));
            }
        }
        errors.sort_by(|a, b| a.0.total_cmp(&b.0));
        eprintln!(
            "{label}: {} stances, fore-aft ratio error {:?}",
            errors.len(),
            errors
                .iter()
                .map(|e| (format!("{:+.4}", e.0), &e.1))
                .collect::<Vec<_>>()
        );
        assert!(errors.len() >= 3, "{label}: {errors:?}");
        for (e, foot) in &errors {
            assert!(e.abs() <= tol, "{label}: {foot}: {e:+.3} against ±{tol}");
        }
    }
}

/// The lab of a corpus trial, as the learned detector's data list groups them
/// (`assets/events/data.tsv`, read once: files of one c3d.org sample set count as one lab); the
/// file's own name where the list has none.
fn lab_of(trial: &str) -> String {
    static LIST: OnceLock<Vec<(String, String)>> = OnceLock::new();
    let list = LIST.get_or_init(|| {
        std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/events/data.tsv"),
        )
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once('\t'))
        .map(|(lab, path)| (lab.to_string(), path.to_string()))
        .collect()
    });
    // A corpus trial is named by its file, a development trial by its file's stem.
    let named = |path: &str| {
        let p = std::path::Path::new(path);
        path.ends_with(trial) || p.file_stem().is_some_and(|s| s == trial)
    };
    list.iter()
        .find(|(_, path)| named(path))
        .map_or_else(|| trial.to_string(), |(lab, _)| lab.clone())
}

/// Choosing the double support out of sample: for each lab of the corpus, the method among
/// `pivot`, `blend`, `smooth`, `hybrid` and `paper` with the lowest median vertical error over
/// the other labs' feet, scored on that lab's feet. `blend` was chosen on all of them (in
/// sample); this is the figure for the choice made without the lab. Measured 2026-12-25: 6
/// labs, `blend` chosen in every fold, so the out-of-sample figure is the default's, 9.4 / 14.7
/// % BW (median / 90th percentile over the 11 feet). `pivot` has `blend`'s vertical loads to the
/// bit and comes first in the list, so the tie goes to it; its fore-aft forces are chosen in
/// `the_virtual_pivot_chosen_leave_one_lab_out`. The design of `blend` itself (its
/// vertical-only form and its weight, `docs/VALIDATION.md`) was looked at on these feet: this
/// holds the last step, the choice among the four, out of sample, not the design.
#[test]
fn the_double_support_chosen_leave_one_lab_out() {
    let corpus: Vec<Vec<&Foot>> = METHODS
        .iter()
        .map(|m| of(by_method(*m), Sample::Corpus))
        .collect();
    if corpus[0].is_empty() {
        return;
    }
    let labs: std::collections::BTreeSet<String> =
        corpus[0].iter().map(|f| lab_of(&f.trial)).collect();
    let vertical = |feet: &[&Foot]| feet.iter().map(|f| f.bw_percent[0]).collect::<Vec<_>>();
    let mut scored = Vec::new();
    let mut chosen = Vec::new();
    for lab in &labs {
        let (k, _) = corpus
            .iter()
            .map(|feet| {
                let others: Vec<&Foot> = feet
                    .iter()
                    .copied()
                    .filter(|f| lab_of(&f.trial) != *lab)
                    .collect();
                percentile(&vertical(&others), 50.0)
            })
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        chosen.push((lab.clone(), METHODS[k]));
        scored.extend(
            corpus[k]
                .iter()
                .copied()
                .filter(|f| lab_of(&f.trial) == *lab),
        );
    }
    let v = vertical(&scored);
    let (median, p90) = (percentile(&v, 50.0), percentile(&v, 90.0));
    eprintln!(
        "chosen by fold: {chosen:?}; out of sample: {median:.1} / {p90:.1} % BW over {} feet",
        v.len()
    );
    assert_eq!(v.len(), corpus[0].len());
    assert!(labs.len() >= 5, "{labs:?}");
    let default = AnalysisOptions::default().double_support;
    assert!(chosen.iter().all(|(_, m)| *m == default), "{chosen:?}");
    assert!(median < 9.8 && p90 < 15.2, "{median:.1} / {p90:.1}");
}

/// What a lower-body set's missing upper body costs: three captures with arm or trunk markers
/// analysed as they are and with those markers taken away (renamed: the lab put on the legs' and
/// pelvis' only), so that the head-arms-trunk follows the hips
/// (`pipeline::HAT_SWAY_OF_HIPS`). Per trial, the mean over its measured feet of the vertical
/// and lateral RMS and of the single-support vertical RMS (where the sum is the foot's: the
/// whole body's error), % BW. Measured (2026-12-25): vertical 2.6 → 2.4 (subject01), 6.2 → 5.9
/// (walking2), 8.9 → 10.4 (newwalk); lateral 2.3 → 2.7, 2.8 → 3.9, 2.1 → 2.4; single support
/// 1.8 → 2.0, 5.6 → 5.9, 7.7 → 8.9. The corpus' lower-body sets err by 5–9.5 % BW in single
/// support: most of that is not their missing upper body. The bounds were set after measuring;
/// subject01 and walking2 are development trials, newwalk a corpus one (the feet's `sample` tag
/// is not read here).
#[test]
fn the_upper_body_costs_little_of_the_error() {
    let corpus = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus/c3d");
    let cases: [(&str, PathBuf, Option<PathBuf>, &[&str]); 3] = [
        (
            "subject01_walk1",
            data("subject01_walk1.trc"),
            Some(data("subject01_walk1_grf.mot")),
            &common::SUBJECT01_UPPER_BODY,
        ),
        (
            "walking2",
            data("walking2.c3d"),
            None,
            &["RFHD", "RBHD", "LFHD", "LBHD", "T10", "C7", "STRN", "CLAV"],
        ),
        (
            "newwalk",
            corpus.join("sample_06__newwalk.c3d"),
            None,
            &["RSHO", "LSHO", "RELB", "LELB", "RWRI", "LWRI"],
        ),
    ];
    let opts = AnalysisOptions::default();
    // Vertical, lateral and single-support vertical, mean over the trial's measured feet.
    let figures = |name: &str, a: &Analysis| {
        let feet = feet_of(name, Sample::Corpus, a, &a.estimate);
        assert!(!feet.is_empty(), "{name}: no measured foot");
        let mean = |f: &dyn Fn(&Foot) -> f64| feet.iter().map(f).sum::<f64>() / feet.len() as f64;
        [
            mean(&|f| f.bw_percent[0]),
            mean(&|f| f.bw_percent[2]),
            mean(&|f| f.vertical_single_double[0]),
        ]
    };
    for (name, path, grf, upper) in cases {
        if !path.exists() {
            eprintln!("{name}: not on this machine, skipped");
            continue;
        }
        let t = io::open_capture(&path, grf.as_deref(), &OpenOptions::default()).unwrap();
        let full = analysis::analyze(&t, &opts).unwrap();
        let mut lower_trial = t.clone();
        let renamed = common::without_markers(&mut lower_trial, upper);
        assert_eq!(
            renamed,
            upper.len(),
            "{name}: every upper-body marker found"
        );
        let lower = analysis::analyze(&lower_trial, &opts).unwrap();
        assert!(
            lower
                .model
                .notes
                .iter()
                .any(|n| n.contains("follows the hips")),
            "{name}: a lower-body set now: {:?}",
            lower.model.notes
        );
        let (f, l) = (figures(name, &full), figures(name, &lower));
        println!(
            "{name}: vertical {:.1} -> {:.1}, lateral {:.1} -> {:.1}, single-support vertical {:.1} -> {:.1} % BW",
            f[0], l[0], f[1], l[1], f[2], l[2]
        );
        assert!((l[0] - f[0]).abs() < 2.0, "{name}: vertical");
        assert!(l[1] - f[1] < 1.5, "{name}: lateral");
        assert!((l[2] - f[2]).abs() < 1.5, "{name}: single support");
    }
}

/// One foot's vertical error over the frames where its stance is measured completely and every
/// foot down is measured: the analysis' estimate, and the default split given the plates' own
/// total force and moment low-passed at the analysis' cut-off (a whole-body estimate as good as
/// the plates, with the kinematics' bandwidth), and by `smooth` (the split that reads no
/// moment); with the error of that low-passed total alone (the bandwidth's share), % BW.
struct SplitOfThePlates {
    trial: String,
    sample: Sample,
    side: &'static str,
    frames: usize,
    /// Ours, default split of the plates' total, `smooth` split of it, the low-pass alone.
    vertical: [f64; 4],
    /// Fore-aft and lateral: ours, the default split of the plates' total.
    horizontal: [[f64; 2]; 2],
}

/// The plates' total force and moment about the origin (each foot's COP × force and free
/// moment), per frame; NaN where a foot's force is not known.
fn plates_total(
    m: &locoproof::dynamics::contacts::FeetGrf,
    up: glam::DVec3,
) -> [Vec<glam::DVec3>; 2] {
    let moment = |f: glam::DVec3, cop: glam::DVec3, free: f64| {
        if f.length() < 1e-9 {
            glam::DVec3::ZERO
        } else {
            cop.cross(f) + up * free
        }
    };
    let n = m.left.len();
    let force = (0..n).map(|i| m.left[i] + m.right[i]).collect();
    let moments = (0..n)
        .map(|i| {
            moment(m.left[i], m.left_cop[i], m.left_free[i])
                + moment(m.right[i], m.right_cop[i], m.right_free[i])
        })
        .collect();
    [force, moments]
}

/// `x` low-passed as the kinematics are, over each run of frames where it is finite (NaN
/// elsewhere and on runs shorter than the filter needs).
fn low_passed(x: &[glam::DVec3], fc_hz: f64, rate_hz: f64) -> Vec<glam::DVec3> {
    use locoproof::kinematics::signal::{filter_trajectory, runs, LowPass};
    let lp = LowPass::new(2, fc_hz, rate_hz).unwrap();
    let mut out = vec![glam::DVec3::NAN; x.len()];
    for r in runs(x.len(), |i| x[i].is_finite()) {
        if r.len() >= lp.min_len() {
            let mut y = x[r.clone()].to_vec();
            filter_trajectory(&mut y, &lp).unwrap();
            out[r].copy_from_slice(&y);
        }
    }
    out
}

fn split_of_the_plates(name: &str, sample: Sample, a: &Analysis) -> Vec<SplitOfThePlates> {
    let Some(m) = a.measured.as_ref() else {
        return Vec::new();
    };
    let opts = AnalysisOptions::default();
    // The cut-off the centres got (a run's is the running one).
    let fc = a
        .model
        .cutoff_hz
        .expect("the analysis low-passes the centres");
    let up = a.up;
    let [force, moment] = plates_total(m, up);
    let (f_lp, m_lp) = (
        low_passed(&force, fc, a.rate_hz),
        low_passed(&moment, fc, a.rate_hz),
    );
    let motions = locoproof::dynamics::segment_motions(&a.model, a.rate_hz);
    let com = locoproof::dynamics::whole_body_com(&motions, a.time_s.len());
    let split = |method| {
        locoproof::dynamics::estimate_grf(&a.model, (&f_lp, &m_lp, &com), &a.contacts, up, method)
    };
    let (ours, smooth) = (split(opts.double_support), split(DoubleSupport::Smooth));
    let mut out = Vec::new();
    for (side, cov, me, e, p, s) in [
        (
            "left",
            &m.left_covered,
            &m.left,
            &a.estimate.left_n,
            &ours.left_n,
            &smooth.left_n,
        ),
        (
            "right",
            &m.right_covered,
            &m.right,
            &a.estimate.right_n,
            &ours.right_n,
            &smooth.right_n,
        ),
    ] {
        let (mut acc, mut k) = ([0.0; 4], 0usize);
        let mut hacc = [[0.0; 2]; 2];
        for i in 0..me.len() {
            if !(cov[i] && m.all_measured(&a.contacts, i)) {
                continue;
            }
            let d = [e[i], p[i], s[i]].map(|x| (x - me[i]).dot(up));
            // The low-pass alone, shared equally between the feet in double support (the
            // split that errs least with that total).
            let share = if a.estimate.double_support[i] {
                0.5
            } else {
                1.0
            };
            let lp = (f_lp[i] - force[i]).dot(up) * share;
            let h =
                [a.progression, a.right[i]].map(|axis| [e[i], p[i]].map(|x| (x - me[i]).dot(axis)));
            if d.iter().chain(h.iter().flatten()).all(|x| x.is_finite()) && lp.is_finite() {
                for (c, x) in d.iter().chain([lp].iter()).enumerate() {
                    acc[c] += x * x;
                }
                for (ha, hd) in hacc.iter_mut().zip(&h) {
                    for (x, y) in ha.iter_mut().zip(hd) {
                        *x += y * y;
                    }
                }
                k += 1;
            }
        }
        if k > 0 {
            out.push(SplitOfThePlates {
                trial: name.to_string(),
                sample,
                side,
                frames: k,
                vertical: acc.map(|s| rms(s, k) / a.body_weight_n * 100.0),
                horizontal: hacc.map(|h| h.map(|s| rms(s, k) / a.body_weight_n * 100.0)),
            });
        }
    }
    out
}

/// Where the per-foot error is, on the frames where every foot down is measured: given the
/// plates' own total force and moment low-passed at the kinematics' cut-off (the whole body
/// known as well as the plates know it, with the kinematics' bandwidth), the default split errs
/// by a corpus median of 3.4 % BW per foot (`smooth`'s the same), within issue 26's 5; the
/// analysis' own estimate errs by 7.7 over the same frames; the low-pass alone, its error shared
/// equally in double support, by 1.6. So the gap to the goal is the whole body's force and
/// moment from the markers, not the split and not the cut-off. On four of the eleven corpus
/// feet no double support is measured on these frames, and the split does not enter (its column
/// is the low-pass's). Development: 5.6, 3.6, 3.6, 3.6. The horizontal axes the same way: fore-aft
/// 4.7 against 1.4 by `pivot` (by `blend`, the default before: 4.4 against 2.0; on these frames
/// `pivot` splits the plates' total better on Codamotion, Innovative Sports and subject01, 0.9–2.5
/// against 2.8–3.8, and worse on sub_labels and newwalk, 3.0–3.6 against 1.9–2.1, the two that
/// raise the estimate's median; development 4.5 against 1.5, 4.5 against 1.7 by `blend`), lateral
/// 3.1 against 0.4 (2.8 against 0.7; the corpus' was 5.0 before the lower-body sets' trunk
/// followed the hips low-passed sideways, `the_head_arms_trunk_sways_as_the_hips_low_passed`).
/// Measured 2026-12-25; out of sample for the corpus but for `blend`'s design (made on these
/// feet) and `pivot`'s height (chosen on them, leave-one-lab-out); the bounds set after
/// measuring.
#[test]
fn the_whole_body_not_the_split_holds_the_error() {
    let mut feet = Vec::new();
    each_analysed_trial(|name, sample, a| feet.extend(split_of_the_plates(name, sample, a)));
    println!(
        "{:58} {:>5} {:>6} {:>6} {:>9} {:>9} {:>9} | {:>7} {:>7}",
        "trial", "side", "frames", "ours", "split", "smooth", "low-pass", "ap ours", "split"
    );
    for f in &feet {
        let (v, ap) = (f.vertical, f.horizontal[0]);
        println!(
            "{:58} {:>5} {:>6} {:>6.1} {:>9.1} {:>9.1} {:>9.1} | {:>7.1} {:>7.1}",
            f.trial, f.side, f.frames, v[0], v[1], v[2], v[3], ap[0], ap[1]
        );
    }
    // The median over a sample's feet of one figure.
    let median_of = |sample: Sample, figure: &dyn Fn(&SplitOfThePlates) -> f64| {
        let v: Vec<f64> = feet
            .iter()
            .filter(|f| f.sample == sample)
            .map(figure)
            .collect();
        percentile(&v, 50.0)
    };
    let median = |sample: Sample, c: usize| median_of(sample, &|f| f.vertical[c]);
    for sample in [Sample::Development, Sample::Corpus] {
        println!(
            "{sample:?}: median vertical, ours {:.1}, the default split of the plates' total {:.1}, smooth's {:.1}, the low-pass alone {:.1} % BW",
            median(sample, 0),
            median(sample, 1),
            median(sample, 2),
            median(sample, 3)
        );
    }
    let dev = median(Sample::Development, 1);
    assert!(
        dev < 4.0 && median(Sample::Development, 0) - dev > 1.5,
        "development {dev:.1}"
    );
    if feet.iter().any(|f| f.sample == Sample::Corpus) {
        let split = median(Sample::Corpus, 1);
        assert!(
            split < 4.0,
            "the split of the plates' total: {split:.1} % BW"
        );
        assert!(median(Sample::Corpus, 3) < 2.5, "the low-pass alone");
        assert!(
            median(Sample::Corpus, 0) - split > 3.5,
            "ours {:.1}",
            median(Sample::Corpus, 0)
        );
    }
    // The horizontal axes the same way: the split of the plates' total within the goal's 4 and
    // 3, the estimate's own error the whole body's.
    let horizontal =
        |sample: Sample, axis: usize, c: usize| median_of(sample, &|f| f.horizontal[axis][c]);
    for sample in [Sample::Development, Sample::Corpus] {
        println!(
            "{sample:?}: median fore-aft, ours {:.1}, the split of the plates' total {:.1}; lateral {:.1}, {:.1} % BW",
            horizontal(sample, 0, 0),
            horizontal(sample, 0, 1),
            horizontal(sample, 1, 0),
            horizontal(sample, 1, 1)
        );
    }
    for (sample, bounds) in [
        (Sample::Development, [(2.5, 2.0), (1.5, 1.5)]),
        (Sample::Corpus, [(3.0, 1.5), (1.0, 2.5)]),
    ] {
        if !feet.iter().any(|f| f.sample == sample) {
            continue;
        }
        for (axis, (split_below, gap_over)) in bounds.into_iter().enumerate() {
            let (ours, split) = (horizontal(sample, axis, 0), horizontal(sample, axis, 1));
            assert!(
                split < split_below && ours - split > gap_over,
                "{sample:?} axis {axis}: ours {ours:.1}, split {split:.1}"
            );
        }
    }
}

/// The sideways cut-off of a lower-body set's head-arms-trunk (`pipeline::HAT_LATERAL_CUTOFF_HZ`),
/// chosen against the plates, leave-one-lab-out. On every lower-body set with plates (the
/// corpus' and subject01, walking2 and newwalk without their upper-body markers), over the frames
/// where every foot down is measured: the sideways force the head-arms-trunk needs (the plates'
/// total low-passed at the kinematics' cut-off, less the legs' m·a) against its mass times the
/// sideways acceleration of the hips' midpoint low-passed at each candidate cut-off, RMS % BW; and
/// against the model's before (0.8 of the hips' sway, as fore-aft still). In each fold the cut-off
/// with the lowest median over the other labs' trials is scored on the lab's own. Measured
/// 2026-12-25: 8 trials of 7 labs; the folds chose 1.25–2 Hz, all labs 1.5; out of sample,
/// median 4.7 → 3.2 % BW. The per-foot lateral error over the corpus' feet went 5.7 → 3.0
/// (median) and 7.5 → 4.4 (90th percentile): `per_foot_grf_against_the_plates`.
#[test]
fn the_head_arms_trunk_sways_as_the_hips_low_passed() {
    use locoproof::model::pipeline::HAT_LATERAL_CUTOFF_HZ;
    const CANDIDATES_HZ: [f64; 7] = [1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0];
    // The order the model's low-pass has (`LowPass::new(2, ..)`, as `low_passed`'s).
    let Some(c) =
        head_arms_trunk_leave_one_lab_out(Along::Sideways, &CANDIDATES_HZ, &|hips, cut, rate| {
            low_passed(hips, cut, rate)
        })
    else {
        return;
    };
    // The folds agree within a band, and the default is the choice on every lab.
    assert!(
        c.chosen.iter().all(|&c| (1.0..=2.0).contains(&c)),
        "{:?}",
        c.chosen
    );
    assert_eq!(c.on_all, HAT_LATERAL_CUTOFF_HZ);
    // The figures VALIDATION and README quote, 4.7 -> 3.2, a little around (set after measuring).
    let (old, ours) = (c.before, c.ours);
    assert!(ours < 0.8 * old, "{old:.2} -> {ours:.2}");
    assert!(old > 4.5 && ours < 3.4, "{old:.2} -> {ours:.2}");
}

/// Fore-aft, a sway gain chosen on the plates the same way gains nothing: the fore-aft force a
/// lower-body set's head-arms-trunk needs (as in
/// [`the_head_arms_trunk_sways_as_the_hips_low_passed`], along the progression) against its mass
/// times the acceleration of the hips' path plus a gain of their sway about it, the gain chosen
/// leave-one-lab-out among 0.3–1.2. Measured 2026-12-25 on the same 8 trials of 7 labs: the
/// folds chose 0.5–0.7 (subject01, walking2 and newwalk stripped of their upper body and
/// Innovative Sports prefer 0.5–0.6, Codamotion, TYPE-3 and type1 0.8–1.0, gait-pig-nz none:
/// 0.6–1.0 within 0.05), out of sample median 4.2 → 4.3 % BW against the model's
/// 0.8 (`pipeline::HAT_SWAY_OF_HIPS`, measured on full-body captures' trunk markers, not on
/// plates), which stays.
#[test]
fn a_fore_aft_sway_gain_chosen_on_the_plates_gains_nothing() {
    const GAINS: [f64; 9] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2];
    let Some(c) = head_arms_trunk_leave_one_lab_out(Along::Forward, &GAINS, &|hips, gain, rate| {
        swaying(hips, gain, rate)
    }) else {
        return;
    };
    assert!(
        c.ours >= 0.97 * c.before,
        "{:.2} -> {:.2}",
        c.before,
        c.ours
    );
    // The folds' choices, a band below the full-body captures' 0.8 (bounds set after measuring).
    assert!(
        c.chosen.iter().all(|&g| (0.4..=0.8).contains(&g)),
        "{:?}",
        c.chosen
    );
}

/// A head-arms-trunk centre's path from the hips' centre, a candidate and the rate (Hz).
type HatModel = dyn Fn(&[glam::DVec3], f64, f64) -> Vec<glam::DVec3>;

/// The axis a head-arms-trunk model is scored along.
#[derive(Clone, Copy)]
enum Along {
    /// The trial's progression.
    Forward,
    /// The frame's right.
    Sideways,
}

/// What [`head_arms_trunk_leave_one_lab_out`] found: the candidate each fold chose (one per
/// lab), the one all labs choose, and the out-of-sample median error of the folds' choices
/// against the model's before (a sway of [`pipeline::HAT_SWAY_OF_HIPS`] about the hips' path), %
/// BW.
struct HatChoice {
    chosen: Vec<f64>,
    on_all: f64,
    before: f64,
    ours: f64,
}

/// The hips' `hips` centre swaying `gain` of their sway about their 1.2 s moving average (their
/// path), the window shortened alike on both sides near a run's ends.
fn swaying(hips: &[glam::DVec3], gain: f64, rate_hz: f64) -> Vec<glam::DVec3> {
    use glam::DVec3;
    let n = hips.len();
    let half = (0.6 * rate_hz).round() as usize;
    let mut out = vec![DVec3::NAN; n];
    for r in locoproof::kinematics::signal::runs(n, |i| hips[i].is_finite()) {
        for k in r.clone() {
            let h = half.min(k - r.start).min(r.end - 1 - k);
            let path = hips[k - h..=k + h].iter().sum::<DVec3>() / (2 * h + 1) as f64;
            out[k] = path + (hips[k] - path) * gain;
        }
    }
    out
}

/// On every lower-body set with plates (the corpus' and subject01, walking2 and newwalk without
/// their upper-body markers), over the frames where every foot down is measured: the force along
/// `along` the head-arms-trunk needs (the plates' total low-passed at the kinematics' cut-off,
/// less the legs' m·a) against its mass times the acceleration of `model(hips, candidate, rate)`
/// for each of `candidates`, RMS % BW; each lab's trials scored by the candidate with the lowest
/// median over the other labs'. None (said on stderr) with fewer than 4 labs.
fn head_arms_trunk_leave_one_lab_out(
    along: Along,
    candidates: &[f64],
    model: &HatModel,
) -> Option<HatChoice> {
    use glam::DVec3;
    use locoproof::model::pipeline::HAT_SWAY_OF_HIPS;
    let corpus = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus/c3d");
    let mut cases: Vec<(String, PathBuf, Option<PathBuf>, Vec<&str>)> = vec![
        (
            "subject01_walk1".into(),
            data("subject01_walk1.trc"),
            Some(data("subject01_walk1_grf.mot")),
            common::SUBJECT01_UPPER_BODY.to_vec(),
        ),
        (
            "walking2".into(),
            data("walking2.c3d"),
            None,
            vec!["RFHD", "RBHD", "LFHD", "LBHD", "T10", "C7", "STRN", "CLAV"],
        ),
        (
            "sample_06__newwalk.c3d".into(),
            corpus.join("sample_06__newwalk.c3d"),
            None,
            vec!["RSHO", "LSHO", "RELB", "LELB", "RWRI", "LWRI"],
        ),
    ];
    for (name, sample, path, grf) in trials() {
        if sample == Sample::Corpus && !cases.iter().any(|c| c.0 == name) {
            cases.push((name, path, grf, Vec::new()));
        }
    }
    // Per trial: its lab, the model's error before, and each candidate's.
    let mut rows: Vec<(String, f64, Vec<f64>)> = Vec::new();
    let mut motions_seen = std::collections::HashSet::new();
    for (name, path, grf, upper) in cases {
        let Ok(mut t) = io::open_capture(&path, grf.as_deref(), &OpenOptions::default()) else {
            continue;
        };
        if !motions_seen.insert(fingerprint(&t)) {
            continue;
        }
        assert_eq!(
            common::without_markers(&mut t, &upper),
            upper.len(),
            "{name}"
        );
        let Ok(a) = analysis::analyze(&t, &AnalysisOptions::default()) else {
            continue;
        };
        let Some(m) = a.measured.as_ref() else {
            continue;
        };
        if !a.model.notes.iter().any(|n| n.contains("follows the hips")) {
            continue;
        }
        let (rate, up, fc) = (a.rate_hz, a.up, a.model.cutoff_hz.unwrap());
        let motions = locoproof::dynamics::segment_motions(&a.model, rate);
        let mass: f64 = motions.iter().map(|s| s.mass_kg).sum();
        let hat = motions.iter().find(|s| s.name == "trunk").unwrap();
        let [force, _] = plates_total(m, up);
        let plates = low_passed(&force, fc, rate);
        let hips = a.model.centres.trajectory("mid_hip").unwrap();
        let n = hips.len();
        // The acceleration as the dynamics take it: a central difference of a central difference.
        let accel =
            |x: &[DVec3], i: usize| (x[i + 2] - x[i] * 2.0 + x[i - 2]) * (rate * rate / 4.0);
        let frames: Vec<usize> = (2..n.saturating_sub(2))
            .filter(|&i| {
                m.all_measured(&a.contacts, i)
                    && (a.contacts.left[i].is_some() || a.contacts.right[i].is_some())
                    && (i - 2..=i + 2).all(|j| hips[j].is_finite())
                    && plates[i].is_finite()
            })
            .collect();
        if frames.len() < 20 {
            continue;
        }
        let axis = |i: usize| match along {
            Along::Forward => a.progression,
            Along::Sideways => a.right[i],
        };
        // Per frame: the force along the axis the head-arms-trunk needs (computed once, for
        // every candidate).
        let needed: Vec<f64> = (0..n)
            .map(|i| {
                let legs: DVec3 = motions
                    .iter()
                    .filter(|s| s.name != "trunk")
                    .map(|s| s.accel_m_s2[i] * s.mass_kg)
                    .sum();
                (plates[i] - legs).dot(axis(i))
            })
            .collect();
        let rms_of = |pred: &dyn Fn(usize) -> f64| {
            let sq: f64 = frames.iter().map(|&i| (pred(i) - needed[i]).powi(2)).sum();
            rms(sq, frames.len()) / (mass * locoproof::dynamics::GRAVITY_M_S2) * 100.0
        };
        // The model before: the centre swaying 0.8 of the hips' sway about their path.
        let sway = swaying(hips, HAT_SWAY_OF_HIPS, rate);
        let before = rms_of(&|i| accel(&sway, i).dot(axis(i)) * hat.mass_kg);
        let now = rms_of(&|i| hat.accel_m_s2[i].dot(axis(i)) * hat.mass_kg);
        let errors: Vec<f64> = candidates
            .iter()
            .map(|&c| {
                let x = model(hips, c, rate);
                rms_of(&|i| accel(&x, i).dot(axis(i)) * hat.mass_kg)
            })
            .collect();
        println!(
            "{name:58} {:>4} frames: before {before:.1}, now {now:.1}, by candidate {:?} % BW",
            frames.len(),
            errors
                .iter()
                .map(|e| (e * 10.0).round() / 10.0)
                .collect::<Vec<_>>()
        );
        rows.push((lab_of(&name), before, errors));
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        (v[(n - 1) / 2] + v[n / 2]) / 2.0
    };
    let choose = |rows: &[&(String, f64, Vec<f64>)]| {
        (0..candidates.len())
            .min_by(|&x, &y| {
                let m = |c: usize| median(rows.iter().map(|r| r.2[c]).collect());
                m(x).total_cmp(&m(y))
            })
            .unwrap()
    };
    let labs: std::collections::BTreeSet<&String> = rows.iter().map(|r| &r.0).collect();
    let (mut ours, mut old, mut chosen) = (Vec::new(), Vec::new(), Vec::new());
    for lab in &labs {
        let others: Vec<_> = rows.iter().filter(|r| &r.0 != *lab).collect();
        let c = choose(&others);
        chosen.push(candidates[c]);
        for r in rows.iter().filter(|r| &r.0 == *lab) {
            ours.push(r.2[c]);
            old.push(r.1);
        }
    }
    let all: Vec<_> = rows.iter().collect();
    let on_all = candidates[choose(&all)];
    let (ours, old) = (median(ours), median(old));
    println!(
        "{} trials of {} labs; chosen per fold {chosen:?}, on all {on_all}; out of sample median {old:.1} -> {ours:.1} % BW",
        rows.len(),
        labs.len()
    );
    if labs.len() < 4 {
        eprintln!("too few labs beside the clone for the choice");
        return None;
    }
    Some(HatChoice {
        chosen,
        on_all,
        before: old,
        ours,
    })
}

/// The heights of the virtual pivot tried, as fractions of the centre of mass's height above the
/// floor (0: the feet's forces point at the centre of mass itself; 100: nearly vertical lines,
/// the body's fore-aft force shared by the vertical loads alone). Measured 2026-12-25, median
/// over the 14 feet: 5.50 at 0, 4.34 at 0.5 (the least), 4.77 at 1.2, 5.00 at 2, 5.44 at 100;
/// `blend` 5.35. The grid ran to 1.2 when the choice was first made; widened after, the choice
/// and every fold's stayed.
const PIVOT_HEIGHTS: [f64; 15] = [
    0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 100.0,
];

/// A foot the plates measure, with its fore-aft RMS, % BW, by `pivot` at each of
/// [`PIVOT_HEIGHTS`] and by `blend` (the horizontal forces before the pivot).
struct PivotFoot {
    trial: String,
    by_height: Vec<f64>,
    blend: f64,
}

/// Every foot the plates measure in a trial of [`trials`] with a double support (each motion
/// once).
fn fore_aft_by_pivot_height() -> &'static [PivotFoot] {
    static FEET: OnceLock<Vec<PivotFoot>> = OnceLock::new();
    FEET.get_or_init(|| {
        let mut out = Vec::new();
        each_analysed_trial(|name, sample, a| {
            if a.measured.is_none() || !a.estimate.double_support.contains(&true) {
                return;
            }
            let motions = locoproof::dynamics::segment_motions(&a.model, a.rate_hz);
            let n = a.time_s.len();
            let (f, m) = locoproof::dynamics::whole_body(&motions, a.up, n);
            let com = locoproof::dynamics::whole_body_com(&motions, n);
            let by = |k: f64| {
                let e = locoproof::dynamics::estimate_grf_with_pivot(
                    &a.model,
                    (&f, &m, &com),
                    &a.contacts,
                    a.up,
                    DoubleSupport::Pivot,
                    k,
                );
                feet_of(name, sample, a, &e)
            };
            let blend = a
                .estimate_by(DoubleSupport::Blend)
                .map(|e| feet_of(name, sample, a, e))
                .expect("the analysis' methods include blend");
            let heights: Vec<Vec<Foot>> = PIVOT_HEIGHTS.iter().map(|k| by(*k)).collect();
            for (j, foot) in blend.iter().enumerate() {
                out.push(PivotFoot {
                    trial: foot.trial.clone(),
                    by_height: heights.iter().map(|feet| feet[j].bw_percent[1]).collect(),
                    blend: foot.bw_percent[1],
                });
            }
        });
        out
    })
}

/// The virtual pivot's height chosen out of sample: for each lab (of the data list's grouping),
/// the height among [`PIVOT_HEIGHTS`] with the
/// lowest median fore-aft error (per foot, over the stance frames the plates measure) over the
/// other labs' feet, the development trials' and the corpus', scored on that lab's feet.
/// Measured 2026-12-25 over the 14 feet of 9 walks of 8 labs (Hamner's run has no double
/// support): the folds chose 0.3–0.7, all labs together 0.5 (the default, so in sample for
/// the per-foot figures of the other tests); out of sample the median fore-aft error fell from
/// `blend`'s 5.35 to 4.47 % BW, the 90th percentile 6.24 → 6.16. The bounds a little above
/// (set after measuring).
#[test]
fn the_virtual_pivot_chosen_leave_one_lab_out() {
    let feet = fore_aft_by_pivot_height();
    let labs: std::collections::BTreeSet<String> = feet.iter().map(|f| lab_of(&f.trial)).collect();
    let median_at = |k: usize, keep: &dyn Fn(&str) -> bool| {
        let v: Vec<f64> = feet
            .iter()
            .filter(|f| keep(&f.trial))
            .map(|f| f.by_height[k])
            .collect();
        percentile(&v, 50.0)
    };
    let best = |keep: &dyn Fn(&str) -> bool| {
        (0..PIVOT_HEIGHTS.len())
            .min_by(|a, b| median_at(*a, keep).total_cmp(&median_at(*b, keep)))
            .unwrap()
    };
    let (mut scored, mut before, mut chosen) = (Vec::new(), Vec::new(), Vec::new());
    for lab in &labs {
        let k = best(&|t: &str| lab_of(t) != *lab);
        chosen.push((lab.clone(), PIVOT_HEIGHTS[k]));
        for f in feet.iter().filter(|f| lab_of(&f.trial) == *lab) {
            scored.push(f.by_height[k]);
            before.push(f.blend);
        }
    }
    let all = PIVOT_HEIGHTS[best(&|_: &str| true)];
    let (after, blend) = (percentile(&scored, 50.0), percentile(&before, 50.0));
    eprintln!(
        "chosen by fold: {chosen:?}; on every lab: {all}; fore-aft out of sample {after:.2} % BW \
         (blend {blend:.2}; 90th percentile {:.2} against {:.2}) over {} feet",
        percentile(&scored, 90.0),
        percentile(&before, 90.0),
        scored.len()
    );
    for (k, h) in PIVOT_HEIGHTS.iter().enumerate() {
        eprintln!("  {h:.1}: median {:.2}", median_at(k, &|_: &str| true));
    }
    assert!(labs.len() >= 7, "{labs:?}");
    assert_eq!(all, locoproof::dynamics::VIRTUAL_PIVOT_ABOVE_COM);
    assert!(
        chosen.iter().all(|(_, k)| (0.3..=0.7).contains(k)),
        "{chosen:?}"
    );
    assert!(
        after < 0.9 * blend && after < 4.6,
        "{after:.2} against {blend:.2}"
    );
    assert!(percentile(&scored, 90.0) < 6.4);
}

/// Every plate of the repository's and the corpus' trials keeps time with the force the motion
/// needs (`verdict::plates::lag_check`: over each plate's single supports, no lag within ±0.15 s
/// beyond 50 ms, or three frames, leaves less than half the vertical error unshifted), but
/// sub_labels' fp2. It leads the motion by 117 ms (seven frames at 60 Hz): there it agrees to
/// 4.6 % BW against 14.9 unshifted, a share of 0.31. Its lab's events sit on that plate's
/// onsets (the left foot strike at 1.041 s is fp2's), so they lead the markers too. The other
/// plates' lowest shares, measured 2026-12-25 after the bound and the share were set a priori:
/// TYPE-3 0.79 (its fp2, a foot partly off it, errs 42 % BW unshifted, 33 at 100 ms), gait-pig-nz
/// 0.91, every other trial above 1 (no lag beyond the bound does better than none); the margin
/// below is set after measuring.
#[test]
fn the_plates_keep_time_with_the_motion_but_one() {
    use locoproof::dynamics::analysis::Status;
    use locoproof::dynamics::verdict::CheckId;
    let mut checked = 0;
    each_analysed_trial(|name, _sample, a| {
        let Some(c) = a
            .validation
            .checks
            .iter()
            .find(|c| c.id == CheckId::PlatesKeepTimeWithTheMotion)
        else {
            assert!(a.measured.is_none(), "{name}: plates, not checked for time");
            return;
        };
        println!("{name:58} {:?} {:?}: {}", c.status, c.value, c.detail);
        if c.status == Status::CannotJudge {
            return;
        }
        checked += 1;
        if name.contains("sub_labels") {
            assert_eq!(c.status, Status::Fail, "{name}: {}", c.detail);
            assert!(c.detail.contains("fp2's force leads"), "{}", c.detail);
            assert!(!c.detail.contains("fp1"), "{}", c.detail);
            let said = |ms: u32| c.detail.contains(&format!("leads the motion's by {ms} ms"));
            assert!((100..=130).any(said), "{}", c.detail);
            assert!(c.value.unwrap() < 0.4, "{:?}", c.value);
        } else {
            assert_eq!(c.status, Status::Pass, "{name}: {}", c.detail);
            assert!(c.value.unwrap() > 0.75, "{name}: {:?}", c.value);
        }
    });
    assert!(checked >= 3, "{checked} trials' plates checked for time");
}
