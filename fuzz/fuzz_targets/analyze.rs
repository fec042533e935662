//! `analyze` (`locoproof::dynamics::analysis::analyze`) on a parsed trial: the embedded sample
//! (subject01 walk, 41 markers, 60 Hz, with its measured GRF) cut to 3–34 frames and edited by
//! the input, four bytes per edit. Every trial must give an analysis or an error, never a panic
//! or a hang.
//!
//! Input: byte 0 the frame count (3 + b % 32), byte 1 the first frame, byte 2 the options (bit 0:
//! a mass is given, bits 1–3 which, bits 4–5 the double-support method, bit 6: no GRF file, bit
//! 7: an event method), then edits `[op, marker, frame, value]`: a sample missing, a marker
//! missing throughout, a sample at the origin, a sample moved, a sample at ±1e300, a label
//! repeated, the point rate changed, a marker removed.
#![no_main]

use std::sync::OnceLock;

use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use locoproof::dynamics::analysis::{analyze, AnalysisOptions};
use locoproof::dynamics::DoubleSupport;
use locoproof::trial::{Markers, Trial};

static SAMPLE: OnceLock<(Trial, Trial)> = OnceLock::new();

fn cut(t: &Trial, start: usize, frames: usize) -> Trial {
    let n = t.markers.count();
    let mut out = t.clone();
    out.markers = Markers {
        labels: t.markers.labels.clone(),
        frames,
        positions_m: t.markers.positions_m[start * n..(start + frames) * n].to_vec(),
    };
    out.first_frame_time_s = t.frame_time_s(start);
    out
}

fuzz_target!(|data: &[u8]| {
    let (sample, grf) = SAMPLE.get_or_init(|| locoproof::samples::sample().expect("the sample reads"));
    if data.len() < 3 {
        return;
    }
    let frames = 3 + usize::from(data[0] % 32);
    let start = usize::from(data[1]) % (sample.frames() - frames);
    let flags = data[2];
    let mut t = cut(sample, start, frames);
    for op in data[3..].chunks_exact(4).take(64) {
        let n = t.markers.count();
        if n == 0 {
            break;
        }
        let m = usize::from(op[1]) % n;
        let f = usize::from(op[2]) % frames;
        let v = f64::from(op[3] as i8);
        let at = t.markers.at(f, m);
        match op[0] % 8 {
            0 => t.markers.set(f, m, DVec3::NAN),
            1 => (0..frames).for_each(|k| t.markers.set(k, m, DVec3::NAN)),
            2 => t.markers.set(f, m, DVec3::ZERO),
            3 => t.markers.set(f, m, at + DVec3::new(v, -v, 0.5 * v) * 0.01),
            4 => t.markers.set(f, m, DVec3::splat(v * 1e300)),
            5 => t.markers.labels[m] = t.markers.labels[usize::from(op[3]) % n].clone(),
            6 => t.point_rate_hz = [1.0, 60.0, 1000.0, 1e-3, 1e6][usize::from(op[3]) % 5],
            _ => {
                let keep: Vec<usize> = (0..n).filter(|&k| k != m).collect();
                let positions = (0..frames)
                    .flat_map(|k| keep.iter().map(move |&j| (k, j)))
                    .map(|(k, j)| t.markers.at(k, j))
                    .collect();
                t.markers = Markers {
                    labels: keep.iter().map(|&j| t.markers.labels[j].clone()).collect(),
                    frames,
                    positions_m: positions,
                };
            }
        }
    }
    let mut opts = AnalysisOptions::default();
    if flags & 1 != 0 {
        opts.model.subject.mass_kg = Some([20.0, 45.0, 72.6, 150.0, 300.0, 60.0, 90.0, 33.3][usize::from(flags >> 1) % 8]);
    }
    opts.double_support = [DoubleSupport::Smooth, DoubleSupport::Hybrid, DoubleSupport::Paper]
        [usize::from(flags >> 4) % 3];
    if flags & 0x80 != 0 {
        opts.events = Some(["best", "speed", "height", "zeni", "forceplate", "visual"][usize::from(flags) % 6].to_string());
    }
    let forces = (flags & 0x40 == 0).then_some(grf);
    let _ = analyze(&t, forces, &opts);
});
