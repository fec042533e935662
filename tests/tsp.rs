//! Temporal-spatial parameters (`events::tsp`, in `analyze`) against an independent computation
//! made here from the files' own markers: events by a coordinate method written in this test
//! (Zeni et al. 2008 on the raw heel and toe markers) on walking2.c3d, by the measured vertical
//! force on the embedded sample; stride and step lengths from the raw heel markers along the
//! pelvis's displacement; speed against the pelvis markers' mean speed. walking2's ANALYSIS
//! group is empty (USED = 0: Nexus stored no temporal-spatial parameters), so there is no
//! vendor figure to compare with.
//!
//! The tolerances are set from what separates the two computations, not from the results: the
//! core measures on low-passed centres and interpolates the events between frames, the test on
//! raw markers at the nearest frame (a frame is 4 ms at 250 Hz, 17 ms at 60 Hz; a heel moving
//! at most ~0.1 m/s at strike moves < 2 mm in a frame); the analysis's own events (`best`)
//! differ from the test's by a few frames, i.e. a few % of a stride in time.

mod common;

use common::data;
use glam::DVec3;
use locoproof::dynamics::analysis;
use locoproof::events::{self, tsp, Events};
use locoproof::io::{self, OpenOptions};
use locoproof::trial::{Side, Trial};

fn marker(t: &Trial, names: &[&str]) -> Vec<DVec3> {
    let i = names
        .iter()
        .find_map(|n| t.markers.find(n))
        .unwrap_or_else(|| panic!("no marker among {names:?}"));
    t.markers.trajectory(i)
}

fn mean_of(ps: &[Vec<DVec3>]) -> Vec<DVec3> {
    (0..ps[0].len())
        .map(|f| ps.iter().map(|p| p[f]).sum::<DVec3>() / ps.len() as f64)
        .collect()
}

struct Raw {
    /// The treadmill belt's velocity (zero overground): positions are taken relative to it.
    belt: DVec3,
    up: DVec3,
    rate: f64,
    t0: f64,
    pelvis: Vec<DVec3>,
    heel: [Vec<DVec3>; 2],
    toe: [Vec<DVec3>; 2],
}

impl Raw {
    /// A marker at frame `f`, relative to the belt.
    fn on_belt(&self, p: &[DVec3], f: usize) -> DVec3 {
        p[f] - self.belt * (self.t0 + f as f64 / self.rate)
    }
    fn frame(&self, t: f64) -> usize {
        (((t - self.t0) * self.rate).round().max(0.0) as usize).min(self.pelvis.len() - 1)
    }
    fn flat(&self, v: DVec3) -> DVec3 {
        v - self.up * v.dot(self.up)
    }
    /// The walk's direction: the pelvis's horizontal displacement over the trial.
    fn forward(&self) -> DVec3 {
        let ok: Vec<usize> = (0..self.pelvis.len())
            .filter(|&f| self.pelvis[f].is_finite())
            .collect();
        let (a, b) = (ok[0], *ok.last().unwrap());
        self.flat(self.on_belt(&self.pelvis, b) - self.on_belt(&self.pelvis, a))
            .normalize()
    }
    /// Zeni et al. 2008: heel strike at the maxima of the heel's forward position relative to
    /// the pelvis, toe off at the minima of the toe's (strict local extrema over ±10 frames
    /// at 250 Hz, ±3 at 60 Hz: 40–50 ms, shorter than any phase of a walk).
    fn zeni(&self) -> Events {
        let fwd = self.forward();
        let w = ((0.045 * self.rate).round() as usize).max(2);
        let mut e = Events::default();
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let rel = |p: &[DVec3]| -> Vec<f64> {
                p.iter()
                    .zip(&self.pelvis)
                    .map(|(a, b)| (*a - *b).dot(fwd))
                    .collect()
            };
            let (h, o) = (rel(&self.heel[k]), rel(&self.toe[k]));
            let f = if side == Side::Left {
                &mut e.left
            } else {
                &mut e.right
            };
            for i in w..h.len().saturating_sub(w) {
                let around = (i - w..=i + w).filter(|&j| j != i);
                if h[i].is_finite() && around.clone().all(|j| h[j] < h[i]) {
                    f.heel_strike.push(self.t0 + i as f64 / self.rate);
                }
                if o[i].is_finite() && around.clone().all(|j| o[j] > o[i]) {
                    f.toe_off.push(self.t0 + i as f64 / self.rate);
                }
            }
        }
        e
    }
    /// Stride lengths and times, step lengths, stance % and the pelvis's mean speed over the
    /// strides, per side, from the raw markers at the events' nearest frames.
    fn figures(&self, e: &Events) -> [Figures; 2] {
        let fwd = self.forward();
        let mut out = [Figures::default(), Figures::default()];
        for (k, (side, other_side)) in [(Side::Left, Side::Right), (Side::Right, Side::Left)]
            .into_iter()
            .enumerate()
        {
            let (me, other) = (e.foot(side), e.foot(other_side));
            let hs = &me.heel_strike;
            for w in hs.windows(2) {
                let (a, b) = (self.frame(w[0]), self.frame(w[1]));
                let heel = &self.heel[k];
                out[k]
                    .stride_m
                    .push((self.on_belt(heel, b) - self.on_belt(heel, a)).dot(fwd));
                out[k].stride_s.push(w[1] - w[0]);
                let pelvis = self.on_belt(&self.pelvis, b) - self.on_belt(&self.pelvis, a);
                out[k]
                    .pelvis_m_s
                    .push(self.flat(pelvis).length() / (w[1] - w[0]));
                if let Some(off) = me.toe_off.iter().find(|&&t| t > w[0] && t < w[1]) {
                    out[k].stance_pct.push(100.0 * (off - w[0]) / (w[1] - w[0]));
                }
            }
            for &h in hs {
                // A step: the other foot struck within the stride before this strike.
                let stride = out[k].stride_s.first().copied().unwrap_or(1.2);
                if other.heel_strike.iter().any(|&o| o < h && o > h - stride) {
                    let f = self.frame(h);
                    out[k]
                        .step_m
                        .push((self.heel[k][f] - self.heel[1 - k][f]).dot(fwd));
                }
            }
        }
        out
    }
}

#[derive(Default, Debug)]
struct Figures {
    stride_m: Vec<f64>,
    stride_s: Vec<f64>,
    step_m: Vec<f64>,
    stance_pct: Vec<f64>,
    pelvis_m_s: Vec<f64>,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn near(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got:.4}, independent {want:.4} (± {tol})"
    );
}

/// The core's figures on `events` against the test's from the raw markers, per side.
fn compare(what: &str, t: &tsp::TemporalSpatial, raw: &[Figures; 2], len_m: f64, time_s: f64) {
    for (k, s) in [&t.left, &t.right].into_iter().enumerate() {
        let r = &raw[k];
        let side = format!("{what}, {}", ["left", "right"][k]);
        assert_eq!(s.cycles, r.stride_s.len(), "{side}: cycles");
        assert!(s.cycles >= 1, "{side}: no cycle");
        near(
            &format!("{side} stride time s"),
            s.stride_time_s,
            mean(&r.stride_s),
            time_s,
        );
        near(
            &format!("{side} stride length m"),
            s.stride_length_m,
            mean(&r.stride_m),
            len_m,
        );
        near(
            &format!("{side} step length m"),
            s.step_length_m,
            mean(&r.step_m),
            len_m,
        );
        near(
            &format!("{side} cadence"),
            s.cadence_steps_per_min,
            120.0 / mean(&r.stride_s),
            120.0 * time_s / mean(&r.stride_s).powi(2) + 0.1,
        );
        near(
            &format!("{side} stance %"),
            s.stance_pct,
            mean(&r.stance_pct),
            100.0 * time_s / mean(&r.stride_s) + 0.5,
        );
        // Speed: the walk's against the pelvis's mean speed over the same strides (the pelvis
        // sways and its speed varies within the stride: 3 % allowed).
        let pelvis = mean(&r.pelvis_m_s);
        near(
            &format!("{side} speed m/s vs the pelvis"),
            s.speed_m_s,
            pelvis,
            0.03 * pelvis,
        );
        assert!(
            s.double_support_pct > 5.0 && s.double_support_pct < 45.0,
            "{side}: double support {} %",
            s.double_support_pct
        );
    }
}

/// walking2.c3d (Vicon Nexus, overground, 250 Hz; out of sample for every bound here): the
/// core on the test's Zeni events agrees with the raw-marker figures to 2 cm and a frame; the
/// analysis's own events (`best`) give strides within 3 cm and 3 frames of them; its speed is
/// the pelvis's within 3 %, in the JSON document and the text report.
#[test]
fn walking2_temporal_spatial_against_its_markers() {
    let t = io::open(&data("walking2.c3d"), &OpenOptions::default()).unwrap();
    let raw = Raw {
        belt: DVec3::ZERO,
        up: t.vertical_axis.unit(),
        rate: t.point_rate_hz,
        t0: t.first_frame_time_s,
        pelvis: mean_of(&[
            marker(&t, &["LASI"]),
            marker(&t, &["RASI"]),
            marker(&t, &["LPSI"]),
            marker(&t, &["RPSI"]),
        ]),
        heel: [marker(&t, &["LCAL"]), marker(&t, &["RCAL"])],
        toe: [marker(&t, &["LMT2"]), marker(&t, &["RMT2"])],
    };
    let zeni = raw.zeni();
    let want = raw.figures(&zeni);
    let a = analysis::analyze(&t, &analysis::AnalysisOptions::default()).unwrap();
    let input = events::input_from_model(&a.model, &t);
    let core = tsp::compute(&input, &zeni, DVec3::ZERO);
    eprintln!("walking2, Zeni events here: {core:?}\nraw: {want:?}");
    compare(
        "walking2 on the test's events",
        &core,
        &want,
        0.02,
        1.0 / raw.rate,
    );
    // The analysis's own events and figures.
    let own = &a.temporal_spatial;
    eprintln!("walking2, the analysis ({}): {own:?}", a.events_method);
    for (k, s) in [&own.left, &own.right].into_iter().enumerate() {
        let r = &want[k];
        near(
            "own stride length",
            s.stride_length_m,
            mean(&r.stride_m),
            0.03,
        );
        near(
            "own stride time",
            s.stride_time_s,
            mean(&r.stride_s),
            3.0 / raw.rate,
        );
        let pelvis = mean(&r.pelvis_m_s);
        near(
            "own speed vs the pelvis",
            s.speed_m_s,
            pelvis,
            0.03 * pelvis,
        );
    }
    let doc = locoproof::report::analysis_json(&a);
    let j = &doc["temporal_spatial"];
    assert_eq!(j["point"], "heel");
    near(
        "JSON speed",
        j["left"]["speed_m_s"].as_f64().unwrap(),
        own.left.speed_m_s,
        1e-9,
    );
    assert!(j["right"]["double_support_pct"].as_f64().is_some());
    let text = locoproof::report::analysis_text(&a);
    assert!(text.contains("temporal-spatial parameters"), "{text}");
    assert!(
        text.contains(&format!("{:.2}", own.right.speed_m_s)),
        "{text}"
    );
}

/// The embedded sample (subject01_walk1, 60 Hz, 2.5 s; out of sample): events from its
/// measured vertical force per foot (above 20 N), found here; the core on them against the raw
/// heel markers; the analysis's speed against the pelvis's.
#[test]
fn the_sample_temporal_spatial_against_its_markers_and_forces() {
    let t = locoproof::samples::sample().unwrap();
    let grf = &t;
    let mut raw = Raw {
        belt: DVec3::ZERO,
        up: t.vertical_axis.unit(),
        rate: t.point_rate_hz,
        t0: t.first_frame_time_s,
        pelvis: mean_of(&[
            marker(&t, &["R.ASIS"]),
            marker(&t, &["L.ASIS"]),
            marker(&t, &["V.Sacral"]),
        ]),
        heel: [marker(&t, &["L.Heel"]), marker(&t, &["R.Heel"])],
        toe: [marker(&t, &["L.Toe.Tip"]), marker(&t, &["R.Toe.Tip"])],
    };
    let up = grf.vertical_axis.unit();
    let mut e = Events::default();
    for g in &grf.ground_reactions {
        let f = match g.side {
            Some(Side::Left) => &mut e.left,
            Some(Side::Right) => &mut e.right,
            _ => continue,
        };
        let on: Vec<bool> = g.force_n.iter().map(|v| v.dot(up) > 20.0).collect();
        for i in 1..on.len() {
            let time = g.first_time_s + i as f64 / g.rate_hz;
            if on[i] && !on[i - 1] {
                f.heel_strike.push(time);
            }
            if !on[i] && on[i - 1] {
                f.toe_off.push(time);
            }
        }
    }
    for f in [&mut e.left, &mut e.right] {
        f.heel_strike.sort_by(f64::total_cmp);
        f.toe_off.sort_by(f64::total_cmp);
    }
    // The sample walks on a treadmill (its pelvis stays put): the belt's velocity is the
    // heels' mean horizontal velocity over the middle half of each stance the forces give.
    let mut v = Vec::new();
    for (k, f) in [&e.left, &e.right].into_iter().enumerate() {
        for &on in &f.heel_strike {
            let Some(&off) = f.toe_off.iter().find(|&&o| o > on) else {
                continue;
            };
            let (a, b) = (
                raw.frame(on + 0.25 * (off - on)),
                raw.frame(off - 0.25 * (off - on)),
            );
            if b > a {
                v.push(raw.flat(raw.heel[k][b] - raw.heel[k][a]) * raw.rate / (b - a) as f64);
            }
        }
    }
    assert!(!v.is_empty(), "no stance in {e:?}");
    raw.belt = v.iter().sum::<DVec3>() / v.len() as f64;
    eprintln!("sample, belt {:?} m/s", raw.belt);
    let want = raw.figures(&e);
    eprintln!("sample, force events {e:?}\nraw: {want:?}");
    let a = analysis::analyze(&t, &analysis::AnalysisOptions::default()).unwrap();
    let input = events::input_from_model(&a.model, &t);
    let core = tsp::compute(&input, &e, raw.belt);
    eprintln!("sample, force events here: {core:?}");
    for (k, s) in [&core.left, &core.right].into_iter().enumerate() {
        let r = &want[k];
        if r.stride_s.is_empty() {
            assert_eq!(s.cycles, 0);
            continue;
        }
        near(
            "sample stride time",
            s.stride_time_s,
            mean(&r.stride_s),
            1e-9,
        );
        near(
            "sample stride length",
            s.stride_length_m,
            mean(&r.stride_m),
            0.02,
        );
        near("sample step length", s.step_length_m, mean(&r.step_m), 0.02);
        let pelvis = mean(&r.pelvis_m_s);
        near(
            "sample speed vs the pelvis",
            s.speed_m_s,
            pelvis,
            0.03 * pelvis,
        );
    }
    assert!(core.left.cycles + core.right.cycles >= 1, "{core:?}");
    let own = &a.temporal_spatial;
    eprintln!("sample, the analysis ({}): {own:?}", a.events_method);
    let pelvis: Vec<f64> = want.iter().flat_map(|r| r.pelvis_m_s.clone()).collect();
    let pelvis = mean(&pelvis);
    for s in [&own.left, &own.right] {
        if s.cycles > 0 {
            near(
                "sample's own speed vs the pelvis",
                s.speed_m_s,
                pelvis,
                0.05 * pelvis,
            );
        }
    }
}
