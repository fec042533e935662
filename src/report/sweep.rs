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
    line_chart(
        &dir.join("grf"),
        &format!("Estimated vertical GRF, left foot, per {}", p.name()),
        "normalised time",
        "N",
        &series,
        false,
    )?;
    let comp = ["vertical", "fore-aft", "lateral"];
    let series: Vec<Series> = (0..3)
        .map(|k| Series {
            name: comp[k].to_string(),
            points: rows.iter().map(|r| (r.value, r.rmse_n[k])).collect(),
        })
        .collect();
    line_chart(
        &dir.join("rmse"),
        &format!("RMS difference from the original GRF against {}", p.name()),
        p.name(),
        "N",
        &series,
        true,
    )?;
    Ok(())
}
