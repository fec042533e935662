//! `locoproof bench`: wall-clock timings of the core steps, median of repeated runs.
//! Benchmarks hold the speed figures (tests do not time anything).

use std::path::Path;
use std::time::Instant;

use anyhow::Result;

use crate::io::{self, OpenOptions};

/// Median and minimum of `repeat` runs of `f`, in milliseconds.
pub fn time_ms<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, f64) {
    let mut v: Vec<f64> = (0..repeat.max(1))
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0])
}

pub fn run(file: Option<&Path>, repeat: usize) -> Result<()> {
    let (name, bytes) = match file {
        Some(p) => (p.display().to_string(), std::fs::read(p)?),
        None => (
            crate::samples::SAMPLE_TRC_NAME.to_string(),
            crate::samples::SAMPLE_TRC.to_vec(),
        ),
    };
    let path = Path::new(&name);
    let opts = OpenOptions::default();
    let trial = io::read_bytes(path, &bytes, &opts)?;
    let (med, min) = time_ms(repeat, || {
        io::read_bytes(path, &bytes, &opts).map(|t| t.frames())
    });
    println!(
        "read {name}: {} frames, {} markers, {} ground-reaction series: median {med:.3} ms, min {min:.3} ms over {repeat} runs",
        trial.frames(),
        trial.markers.count(),
        trial.ground_reactions.len()
    );
    detectors_and_model(&trial, &name, repeat);
    // The whole analysis of the embedded sample (markers + its GRF), then an hour of capture.
    if let Ok(markers) = crate::samples::sample() {
        let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
        opts.model.subject.mass_kg = Some(crate::samples::SAMPLE_MASS_KG);
        sample(&markers, &opts, repeat);
        #[cfg(feature = "gui")]
        window(&markers, &opts, repeat);
        hour(&markers, &opts);
    }
    Ok(())
}

/// Detection on a scripted walk, and the model of the file.
fn detectors_and_model(trial: &crate::trial::Trial, name: &str, repeat: usize) {
    let (walk, _) = crate::events::scripted_walk(600.0, 100.0);
    let thr = crate::events::Thresholds::default();
    let (med, min) = time_ms(repeat.min(50), || {
        crate::events::detect(&walk, "best", crate::events::SupportSet::HeelToe, &thr)
    });
    println!("events (best = speed + zeni) on a scripted 10-minute walk at 100 Hz: median {med:.3} ms, min {min:.3} ms");
    let w = walk.walk();
    let (med, min) = time_ms(repeat.min(20), || {
        crate::events::learned::detect_shipped(&walk, &w)
    });
    println!(
        "events (learned, shipped weights) on the same walk: median {med:.3} ms, min {min:.3} ms"
    );
    if let Ok((set, _, _)) = crate::model::pipeline::choose_set(trial, None) {
        let opts = crate::model::pipeline::ModelOptions {
            markerset: Some(set),
            ..Default::default()
        };
        let (med, min) = time_ms(repeat, || {
            crate::model::pipeline::build(trial, &opts)
                .map(|m| m.body.mass_kg)
                .ok()
        });
        println!(
            "model + angles of {name}: median {med:.3} ms, min {min:.3} ms over {repeat} runs"
        );
        learned_on(trial, &opts, name, repeat);
    }
}

/// The learned detector on the file's own model input (features and classifier, per trial).
fn learned_on(
    trial: &crate::trial::Trial,
    opts: &crate::model::pipeline::ModelOptions,
    name: &str,
    repeat: usize,
) {
    let Ok(m) = crate::model::pipeline::build(trial, opts) else {
        return;
    };
    let input = crate::events::input_from_model(&m, trial);
    let walk = input.walk();
    let (med, min) = time_ms(repeat, || {
        crate::events::learned::detect_shipped(&input, &walk).map(|e| e.count())
    });
    println!(
        "events (learned) on {name} ({} frames): median {med:.3} ms, min {min:.3} ms per trial over {repeat} runs",
        input.pelvis.len()
    );
}

/// What the checks and the verdict cost within `analyze`: their median time against the whole
/// analysis's (the laws of physics are meant to cost under a tenth of it).
fn verdict_share(
    markers: &crate::trial::Trial,
    opts: &crate::dynamics::analysis::AnalysisOptions,
    repeat: usize,
    what: &str,
) {
    let mut verdict_ms = Vec::new();
    let (whole, _) = time_ms(repeat.min(100), || {
        if let Ok(a) = crate::dynamics::analysis::analyze(markers, opts) {
            verdict_ms.push(a.verdict_s * 1000.0);
        }
    });
    verdict_ms.sort_by(f64::total_cmp);
    if let Some(&v) = verdict_ms.get(verdict_ms.len() / 2) {
        println!(
            "checks and verdict of {what}: median {v:.3} ms of analyze's {whole:.3} ms ({:.1} %)",
            100.0 * v / whole
        );
    }
}

/// The analysis and the sweeps of the embedded sample.
fn sample(
    markers: &crate::trial::Trial,
    opts: &crate::dynamics::analysis::AnalysisOptions,
    repeat: usize,
) {
    let (med, min) = time_ms(repeat.min(100), || {
        crate::dynamics::analysis::analyze(markers, opts)
            .map(|a| a.body_weight_n)
            .ok()
    });
    println!(
        "analyze of the sample ({} frames): median {med:.3} ms, min {min:.3} ms",
        markers.frames()
    );
    verdict_share(markers, opts, repeat, "the sample");
    verdict_share(
        &markers.clone().without_plates(),
        opts,
        repeat,
        "the sample without its plates",
    );
    for p in [
        crate::adapt::Param::Scale,
        crate::adapt::Param::Style,
        crate::adapt::Param::Speed,
    ] {
        let values = p.default_values();
        let (med, min) = time_ms(repeat.min(10), || {
            crate::adapt::sweep(markers, p, &values, opts, |_| {})
                .map(|r| r.1.len())
                .ok()
        });
        println!(
            "sweep of {} ({} values) on the sample: median {med:.1} ms, min {min:.1} ms",
            p.name(),
            values.len()
        );
    }
}

/// The window's CPU work: the scene of a frame, the detector and adaptation panels.
#[cfg(feature = "gui")]
fn window(
    markers: &crate::trial::Trial,
    opts: &crate::dynamics::analysis::AnalysisOptions,
    repeat: usize,
) {
    if let Ok(a) = crate::dynamics::analysis::analyze(markers, opts) {
        let mut scene = crate::render::Scene::default();
        let mid = markers.frames() / 2;
        let t = markers.frame_time_s(mid);
        let (med, min) = time_ms(repeat.max(100), || {
            crate::ui::scene::build(&mut scene, markers, t);
            crate::ui::scene::add_model(&mut scene, &a, mid);
            scene.cylinders.len()
        });
        println!(
            "viewport scene of one frame ({} cylinders, {} spheres, {} arrows, {} lines): median {:.1} µs, min {:.1} µs",
            scene.cylinders.len(),
            scene.spheres.len(),
            scene.arrows.len(),
            scene.lines.len(),
            med * 1000.0,
            min * 1000.0
        );
        // The window's panels: re-detection with scoring, the adapted analysis, its ghost.
        let mut detectors = crate::ui::detectors::DetectorPanel::default();
        detectors.reference = crate::ui::detectors::Reference::ForcePlates;
        let (med, min) = time_ms(repeat.max(100), || {
            detectors.invalidate();
            detectors.refresh(markers, Some(&a), 1, &[]);
            detectors.results.len()
        });
        println!(
            "detector panel: re-detection of {} methods and their scores against the plates: median {med:.3} ms, min {min:.3} ms",
            detectors.results.len()
        );
        let mut adaptation = crate::ui::adaptation::AdaptPanel::default();
        adaptation.set(crate::adapt::Param::Style, 0.9);
        let mut scale = 1.2;
        let (med, min) = time_ms(repeat.min(50), || {
            // A new value each time, as a dragged slider gives.
            scale += 1e-3;
            adaptation.set(crate::adapt::Param::Scale, scale);
            adaptation.refresh(markers, Some(&a), opts, 1)
        });
        println!(
            "adaptation panel: scale and style applied, analysed and compared: median {med:.3} ms, min {min:.3} ms"
        );
        adaptation.set(crate::adapt::Param::Dof, 26.0);
        let (med, min) = time_ms(repeat.min(20), || {
            scale += 1e-3;
            adaptation.set(crate::adapt::Param::Scale, scale);
            adaptation.refresh(markers, Some(&a), opts, 1)
        });
        println!(
            "adaptation panel with 26 dof (and the same motion on the 38-dof chain to compare): median {med:.3} ms, min {min:.3} ms"
        );
        adaptation.set(crate::adapt::Param::Dof, 38.0);
        adaptation.refresh(markers, Some(&a), opts, 1);
        if let Some(ad) = adaptation.adapted() {
            let (med, min) = time_ms(repeat.max(100), || {
                crate::ui::scene::build(&mut scene, markers, t);
                crate::ui::scene::add_model(&mut scene, &a, mid);
                crate::ui::scene::add_ghost(&mut scene, &ad.analysis, mid);
                scene.cylinders.len()
            });
            println!(
                "viewport scene with the adapted ghost ({} cylinders, {} spheres, {} arrows): median {:.1} µs, min {:.1} µs",
                scene.cylinders.len(),
                scene.spheres.len(),
                scene.arrows.len(),
                med * 1000.0,
                min * 1000.0
            );
        }
    }
}

/// The benchmark's hour at 100 Hz: the sample's frames repeated to 360 000 and played at 100 Hz
/// (the cost is per frame; the speeds are not the walk's).
fn the_hour(markers: &crate::trial::Trial) -> crate::trial::Trial {
    let mut hour = repeat_trial(markers, 360_000);
    hour.point_rate_hz = 100.0;
    hour
}

type Writer = fn(&crate::trial::Trial, &mut dyn std::io::Write) -> std::io::Result<()>;
const HOUR_WRITERS: [(&str, Writer); 2] =
    [("trc", io::trc::write_to), ("c3d", io::c3d::write_points)];

/// `bench --hour-files DIR`: the hour written as `DIR/hour.trc` and `DIR/hour.c3d` (atomically).
pub fn write_hour_files(dir: &Path) -> Result<()> {
    let markers = crate::samples::sample()?.without_plates();
    let hour = the_hour(&markers);
    std::fs::create_dir_all(dir)?;
    for (ext, write) in HOUR_WRITERS {
        let p = dir.join(format!("hour.{ext}"));
        io::write::write_atomic_with(&p, |w| write(&hour, w), |_| Ok(()))?;
        println!(
            "{}: {} frames at {} Hz, {} markers, {} MB",
            p.display(),
            hour.frames(),
            hour.point_rate_hz,
            hour.markers.count(),
            std::fs::metadata(&p).map_or(0, |m| m.len()) / 1_000_000
        );
    }
    Ok(())
}

/// An hour of capture at 100 Hz.
fn hour(markers: &crate::trial::Trial, opts: &crate::dynamics::analysis::AnalysisOptions) {
    let hour = the_hour(markers);
    read_hour_files(&hour);
    let t = Instant::now();
    let a = crate::dynamics::analysis::analyze(&hour, opts);
    println!(
        "analyze of an hour at {} Hz ({} frames, the sample repeated, no plates): {:.2} s ({})",
        hour.point_rate_hz,
        hour.frames(),
        t.elapsed().as_secs_f64(),
        if a.is_ok() { "ok" } else { "failed" }
    );
}

/// Reading an hour of capture from the disk as a user's file is read (`io::open`: the TRC
/// streamed in blocks of rows parsed in parallel, the C3D read in batches of frames): the hour
/// written as TRC (about 450 MB of text) and as C3D (float) into the temporary folder, timed,
/// then removed.
fn read_hour_files(hour: &crate::trial::Trial) {
    let dir = std::env::temp_dir();
    for (ext, write) in HOUR_WRITERS {
        let p = dir.join(format!("locoproof-bench-hour-{}.{ext}", std::process::id()));
        let written = std::fs::File::create(&p).and_then(|f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            write(hour, &mut w)?;
            std::io::Write::flush(&mut w)
        });
        let size_mb = std::fs::metadata(&p).map_or(0, |m| m.len()) / 1_000_000;
        let t = Instant::now();
        let read = written
            .map_err(anyhow::Error::from)
            .and_then(|()| Ok(io::open(&p, &OpenOptions::default())?));
        println!(
            "read an hour at {} Hz from {ext} ({size_mb} MB, {} markers): {:.2} s ({})",
            hour.point_rate_hz,
            hour.markers.count(),
            t.elapsed().as_secs_f64(),
            match &read {
                Ok(t) => format!("{} frames", t.frames()),
                Err(e) => format!("failed: {e}"),
            }
        );
        let _ = std::fs::remove_file(&p);
    }
}

/// A trial made of `trial`'s frames repeated (each copy starts where the first did) up to `frames`.
pub fn repeat_trial(trial: &crate::trial::Trial, frames: usize) -> crate::trial::Trial {
    let mut out = trial.clone();
    let n = trial.frames();
    let m = trial.markers.count();
    let mut pos = Vec::with_capacity(frames * m);
    for f in 0..frames {
        let k = f % n;
        pos.extend_from_slice(&trial.markers.positions_m[k * m..(k + 1) * m]);
    }
    out.markers.positions_m = pos;
    out.markers.frames = frames;
    out.without_plates()
}
