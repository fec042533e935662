//! `analyze --sto DIR`: the analysis as OpenSim storage files.

use std::path::Path;

use anyhow::{Context, Result};

use crate::io::write_atomic;

/// The files [`write_sto_files`] may write into its folder.
pub const FILES: [&str; 5] = [
    "grf_estimated.sto",
    "moments.sto",
    "residuals.sto",
    "joint_loads_estimated_grf.sto",
    "joint_loads_measured_grf.sto",
];

/// An OpenSim storage file (version 1 header, tab-separated).
pub fn sto_text(name: &str, labels: &[String], time_s: &[f64], columns: &[Vec<f64>]) -> String {
    let mut s = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime",
        time_s.len(),
        labels.len() + 1
    );
    for l in labels {
        s += "\t";
        s += l;
    }
    s += "\n";
    for (i, t) in time_s.iter().enumerate() {
        s += &format!("{t:.8}");
        for c in columns {
            let v = c[i];
            s += &format!(
                "\t{}",
                if v.is_finite() {
                    format!("{v:.8}")
                } else {
                    "NaN".into()
                }
            );
        }
        s += "\n";
    }
    s
}

/// `analyze --sto DIR`: estimated GRF in OpenSim's ExternalLoads layout (right `ground_*`,
/// left `1_ground_*`), measured-GRF and estimated-GRF sagittal moments, residuals.
pub fn write_sto_files(a: &crate::dynamics::analysis::Analysis, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (prefix, f, p) in [
        ("", &a.estimate.right_n, &a.estimate.right_cop_m),
        ("1_", &a.estimate.left_n, &a.estimate.left_cop_m),
    ] {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            labels.push(format!("{prefix}ground_force_v{axis}"));
            cols.push(f.iter().map(|v| v[k]).collect());
        }
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            labels.push(format!("{prefix}ground_force_p{axis}"));
            cols.push(
                p.iter()
                    .map(|v| if v.is_finite() { v[k] } else { 0.0 })
                    .collect(),
            );
        }
        for axis in ["x", "y", "z"] {
            labels.push(format!("{prefix}ground_torque_{axis}"));
            cols.push(vec![0.0; a.time_s.len()]);
        }
    }
    write_atomic(
        &dir.join("grf_estimated.sto"),
        sto_text("grf_estimated", &labels, &a.time_s, &cols).as_bytes(),
    )?;
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut add = |src: &str, l: &crate::dynamics::Sagittal, r: &crate::dynamics::Sagittal| {
        for (side, m) in [("r", r), ("l", l)] {
            for (j, v) in [
                ("hip_extension", &m.hip),
                ("knee_extension", &m.knee),
                ("ankle_plantarflexion", &m.ankle),
            ] {
                labels.push(format!("{j}_{side}_moment_{src}"));
                cols.push(v.clone());
            }
        }
    };
    add(
        "estimated_grf",
        &a.moments_estimated.0,
        &a.moments_estimated.1,
    );
    if let Some((l, r)) = &a.moments_measured {
        add("measured_grf", l, r);
    }
    write_atomic(
        &dir.join("moments.sto"),
        sto_text("sagittal_moments", &labels, &a.time_s, &cols).as_bytes(),
    )?;
    if !a.residual_force_n.is_empty() {
        let mut labels = Vec::new();
        let mut cols = Vec::new();
        for (what, v) in [
            ("force", &a.residual_force_n),
            ("moment", &a.residual_moment_nm),
        ] {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                labels.push(format!("residual_{what}_{axis}"));
                cols.push(v.iter().map(|p| p[k]).collect());
            }
        }
        write_atomic(
            &dir.join("residuals.sto"),
            sto_text("residuals", &labels, &a.time_s, &cols).as_bytes(),
        )?;
    }
    // Every joint's load, named as OpenSim's JointReaction names its columns.
    for (what, joints) in [
        ("estimated_grf", Some(&a.joints_estimated)),
        ("measured_grf", a.joints_measured.as_ref()),
    ] {
        let Some(joints) = joints else { continue };
        let frames = crate::dynamics::joints::SegmentFrames::new(&a.model, a.up);
        let mut labels = Vec::new();
        let mut cols: Vec<Vec<f64>> = Vec::new();
        for j in joints {
            let (fj, mj) = j.in_joint_frame(&frames);
            for (frame, f, m) in [
                ("ground", &j.force_n, &j.moment_nm),
                (j.proximal.as_str(), &fj, &mj),
            ] {
                for (q, v) in [("f", f), ("m", m)] {
                    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                        labels.push(format!("{}_on_{}_in_{frame}_{q}{axis}", j.name, j.distal));
                        cols.push(v.iter().map(|p| p[k]).collect());
                    }
                }
            }
        }
        write_atomic(
            &dir.join(format!("joint_loads_{what}.sto")),
            sto_text("joint_loads", &labels, &a.time_s, &cols).as_bytes(),
        )?;
    }
    Ok(())
}
