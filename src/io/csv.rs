//! `forces --csv`: every ground-reaction series of a trial, per sample.

use std::io::Write;

use thiserror::Error;

use crate::trial::Trial;

/// Why the `forces` CSV could not be written.
#[derive(Debug, Error)]
pub enum CsvError {
    #[error("the file has no force plates or ground reaction columns")]
    NoGroundReactions,
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// Writes the `forces` CSV.
pub fn write_forces(t: &Trial, out: &mut dyn Write) -> Result<(), CsvError> {
    let g = &t.ground_reactions;
    if g.is_empty() {
        return Err(CsvError::NoGroundReactions);
    }
    let n = g.iter().map(|r| r.len()).max().unwrap_or(0);
    let mut header = String::from("time_s");
    for k in 1..=g.len() {
        header += &format!(
            ",fp{k}_fx_n,fp{k}_fy_n,fp{k}_fz_n,fp{k}_cop_x_m,fp{k}_cop_y_m,fp{k}_cop_z_m,fp{k}_free_moment_nm"
        );
    }
    writeln!(out, "{header}")?;
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    let mut line = String::new();
    for i in 0..n {
        line.clear();
        line += &format!("{}", g[0].time_s(i));
        for r in g {
            if i < r.len() {
                let f = r.force_n[i];
                let c = r.cop_m[i];
                line += &format!(
                    ",{},{},{},{},{},{},{}",
                    num(f.x),
                    num(f.y),
                    num(f.z),
                    num(c.x),
                    num(c.y),
                    num(c.z),
                    num(r.free_moment_nm[i])
                );
            } else {
                line += ",,,,,,,";
            }
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}
