//! `sweep --out DIR`: the sweep's JSON, CSV and plots.

use std::path::Path;

use anyhow::{Context, Result};
use serde_json::json;

use crate::io::write_atomic;

/// The files [`write_sweep`] writes into its folder.
pub const FILES: [&str; 6] = [
    "sweep.json",
    "grf.csv",
    "grf.svg",
    "grf.png",
    "rmse.svg",
    "rmse.png",
];

/// `sweep --out DIR`: sweep.json, grf.csv, grf.svg/png, rmse.svg/png.
pub fn write_sweep(
    dir: &Path,
    p: crate::adapt::Param,
    original: &crate::dynamics::analysis::Analysis,
    rows: &[crate::adapt::SweepValue],
) -> Result<()> {
    use crate::plot::{line_chart, Series};
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut doc = json!({
        "param": p.name(),
        // The original as `analyze` judges it: the same mass, events and plate figures.
        "original": {
            "mass_kg": original.model.body.mass_kg,
            "mass_source": original.model.body.mass_source,
            "events": {"method": original.events_method, "left": original.events.left, "right": original.events.right},
            "rmse_bw": original.validation.rmse.as_ref().map(|r| json!({"left": r.left_bw, "right": r.right_bw})),
            "verdict": original.validation.verdict,
            "physics": crate::adapt::physics_checks(original),
        },
        "values": rows,
    });
    if p == crate::adapt::Param::Scale && rows.len() >= 2 {
        let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.grf_scale).collect();
        let (a, b, r2) = crate::adapt::line_fit(&x, &y);
        doc["scale_fit"] = json!({"grf_scale_per_morphology_scale": a, "intercept": b, "r2": r2,
            "note": "GRF scale factor k (F_adapted ≈ k·F_original, least squares) against morphology scale; a quadratic law is expected when mass ∝ scale²"});
    }
    write_atomic(
        &dir.join("sweep.json"),
        serde_json::to_string_pretty(&doc)?.as_bytes(),
    )?;
    let n = rows.first().map_or(0, |r| r.vertical_left_n.len());
    let mut csv = String::from("cycle");
    for r in rows {
        csv += &format!(",left_vertical_n_{0},right_vertical_n_{0}", r.value);
    }
    csv += "\n";
    for i in 0..n {
        csv += &format!("{}", i as f64 / (n - 1).max(1) as f64);
        for r in rows {
            csv += &format!(",{},{}", r.vertical_left_n[i], r.vertical_right_n[i]);
        }
        csv += "\n";
    }
    write_atomic(&dir.join("grf.csv"), csv.as_bytes())?;
    let series: Vec<Series> = rows
        .iter()
        .map(|r| Series {
            name: format!("{} = {}", p.name(), r.value),
            points: r
                .vertical_left_n
                .iter()
                .enumerate()
                .map(|(i, v)| (i as f64 / (n - 1).max(1) as f64, *v))
                .collect(),
        })
        .collect();
    let grf = line_chart(
        &format!("Estimated vertical GRF, left foot, per {}", p.name()),
        "normalised time",
        "N",
        &series,
        false,
    );
    let comp = ["vertical", "fore-aft", "lateral"];
    let series: Vec<Series> = (0..3)
        .map(|k| Series {
            name: comp[k].to_string(),
            points: rows.iter().map(|r| (r.value, r.rmse_n[k])).collect(),
        })
        .collect();
    let rmse = line_chart(
        &format!("RMS difference from the original GRF against {}", p.name()),
        p.name(),
        "N",
        &series,
        true,
    );
    // Every chart rendered before any is written: a failure leaves none half-done.
    let mut files = Vec::new();
    for (stem, chart) in [("grf", &grf), ("rmse", &rmse)] {
        files.push((
            format!("{stem}.svg"),
            crate::plot::chart_svg(chart)?.into_bytes(),
        ));
        files.push((format!("{stem}.png"), crate::plot::chart_png(chart)?));
    }
    for (name, bytes) in files {
        write_atomic(&dir.join(name), &bytes)?;
    }
    Ok(())
}

/// The text `sweep` prints: one line per value (verdict, RMS from the original, peak, mass),
/// then a table of every physics check per value: its status letter (`P` pass, `F` fail, `?`
/// cannot judge) and its value.
pub fn sweep_text(p: crate::adapt::Param, rows: &[crate::adapt::SweepValue]) -> String {
    use crate::adapt::number;
    use crate::dynamics::verdict::Status;
    let mut text = String::new();
    for r in rows {
        text += &format!(
            "{} {:>5}: {:<9} RMS vs original (vertical, fore-aft, lateral) {:>6.1} {:>6.1} {:>6.1} N, peak vertical {:>6.0} N, mass {:.1} kg\n",
            p.name(), number(r.value), r.verdict, r.rmse_n[0], r.rmse_n[1], r.rmse_n[2], r.peak_vertical_grf_n, r.mass_kg
        );
    }
    // The checks in the order the first value gives them; a value without one shows "-".
    let mut ids: Vec<crate::dynamics::verdict::CheckId> = Vec::new();
    for c in rows.iter().flat_map(|r| &r.physics) {
        if !ids.contains(&c.id) {
            ids.push(c.id);
        }
    }
    if ids.is_empty() {
        return text;
    }
    let width = ids.iter().map(|id| id.as_str().len()).max().unwrap_or(0);
    text += &format!(
        "physics checks per {} (P pass, F fail, ? cannot judge; value in the check's unit)\n{:<width$}",
        p.name(),
        "check"
    );
    for r in rows {
        text += &format!(" {:>11}", number(r.value));
    }
    text += "\n";
    for id in ids {
        text += &format!("{:<width$}", id.as_str());
        for r in rows {
            let cell = match r.physics.iter().find(|c| c.id == id) {
                None => "-".to_string(),
                Some(c) => {
                    let letter = match c.status {
                        Status::Pass => 'P',
                        Status::Fail => 'F',
                        Status::CannotJudge => '?',
                    };
                    match c.value {
                        Some(v) if v.is_finite() => format!("{letter} {v:.3}"),
                        _ => letter.to_string(),
                    }
                }
            };
            text += &format!(" {cell:>11}");
        }
        text += "\n";
    }
    text
}
