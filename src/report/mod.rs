//! What the commands and the window print and write about results: the `model` and `analyze`
//! JSON documents and text reports, OpenSim storage files of an analysis, the sweep's files and
//! plots, and the analysed skeleton as a glTF scene; `files` opens the captures the commands
//! name and gives the core their trials. It sits above the analysis (it reads
//! [`crate::dynamics::analysis::Analysis`] and [`crate::model`]) and below the command line and
//! the window, which both call it.

pub mod analysis_doc;
pub mod files;
pub mod glb;
pub mod norms;
pub mod sto;
pub mod survey;
pub mod sweep;

use serde_json::{json, Value};

/// The `model --json` document.
pub fn model_json(m: &crate::model::pipeline::Model, with_angles: bool) -> Value {
    let b = &m.body;
    let posture = m.posture();
    let mut doc = json!({
        "markerset": m.markerset,
        "sex": b.sex,
        "mass_kg": b.mass_kg,
        "height_m": b.height_m,
        "mass_source": b.mass_source,
        "height_source": b.height_source,
        "tables": b.tables,
        "segments": b.segments.iter().map(|s| json!({
            "name": s.name,
            "proximal": s.proximal,
            "distal": s.distal,
            "table": s.table,
            "mass_kg": s.mass_kg,
            "length_m": s.length_m,
            "com_from_proximal": s.com_from_proximal,
            "inertia_kg_m2": s.inertia_kg_m2,
            "radius_m": s.radius_m,
        })).collect::<Vec<_>>(),
        "dof": posture.dof,
        "joints": posture.reports,
        "kk_table": posture.kk,
        "calibrated_centres": m.calibrated,
        "gaps": m.gaps,
        "notes": b.notes,
    });
    if with_angles {
        doc["angles"] = serde_json::to_value(&m.angles).unwrap_or(Value::Null);
    }
    doc
}

/// The `analyze --json` document as a JSON tree (small trials, tests; the command line streams
/// [`analysis_doc::AnalysisDoc`] instead).
pub fn analysis_json(a: &crate::dynamics::analysis::Analysis) -> Value {
    serde_json::to_value(analysis_doc::AnalysisDoc {
        a,
        opts: Default::default(),
    })
    .unwrap_or(Value::Null)
}

/// The `analyze` text report: the subject, the gait and its bouts, the temporal-spatial
/// parameters, the GRF errors against the plates, the plates' contacts and the double-support
/// methods, the notes, every check and the verdict.
pub fn analysis_text(a: &crate::dynamics::analysis::Analysis) -> String {
    use crate::dynamics::analysis::Status;
    let b = &a.model.body;
    let g = &a.validation.gait;
    let mut s = format!(
        "mass {:.1} kg ({:?}), body weight {:.0} N, events by {}, {} frames at {} Hz\n",
        b.mass_kg,
        b.mass_source,
        a.body_weight_n,
        a.events_method,
        a.time_s.len(),
        a.rate_hz
    );
    s += &format!("gait: {} ({})\n", g.kind.name(), g.why);
    if !a.bouts.is_empty() {
        s += &format!("bouts: {}\n", crate::dynamics::bouts::describe(&a.bouts));
    }
    s += &tsp_text(&a.temporal_spatial);
    if let Some(r) = &a.validation.rmse {
        s += "GRF RMS error vs plates over the stance frames they measure completely, % BW (vertical, fore-aft, lateral):\n";
        for (side, bw, frames) in [
            ("left", r.left_bw, r.left_frames),
            ("right", r.right_bw, r.right_frames),
        ] {
            if frames == 0 {
                s += &format!(
                    "  {side:<5} no stance of this foot is measured completely by the plates\n"
                );
            } else {
                s += &format!("  {side:<5} {} ({frames} frames)\n", percent3(bw));
            }
        }
    }
    if let Some(m) = &a.measured {
        s += &plates_text(a, m);
    }
    for note in a.model.notes.iter().chain(&b.notes) {
        s += &format!("note: {note}\n");
    }
    for c in &a.validation.checks {
        let mark = match c.status {
            Status::Pass => "ok",
            // Over its bound, reported only: it does not change the verdict.
            Status::Fail if c.role == crate::dynamics::verdict::Role::Informs => "over, reported",
            Status::Fail => "FAIL",
            Status::CannotJudge => "cannot judge",
        };
        let value = c
            .value
            .map_or(String::new(), |v| format!(" {v:.2} ({})", c.bound));
        s += &format!("  [{mark}] {}:{value} {}\n", c.name, c.detail);
    }
    s += &format!("verdict: {}\n", a.validation.verdict);
    for r in &a.validation.reasons {
        s += &format!("  because {r}\n");
    }
    for r in &a.validation.notes {
        s += &format!("  note: {r}\n");
    }
    s
}

/// A fraction as a percentage, three components: "12.3 4.5 6.7".
fn percent3(v: [f64; 3]) -> String {
    format!(
        "{:.1} {:.1} {:.1}",
        v[0] * 100.0,
        v[1] * 100.0,
        v[2] * 100.0
    )
}

/// The plates' lines of the text report: each contact and its foot, the stances not measured,
/// and every double-support method's errors side by side.
fn plates_text(
    a: &crate::dynamics::analysis::Analysis,
    m: &crate::dynamics::contacts::FeetGrf,
) -> String {
    let mut s = String::new();
    for c in &m.contacts {
        s += &format!(
            "plate contact {} {:.3}–{:.3} s, peak {:.0} N: {} ({})\n",
            c.series,
            c.start_s,
            c.end_s,
            c.peak_vertical_n,
            c.side
                .map_or("no foot".to_string(), |x| format!("{x:?} foot")
                    .to_lowercase()),
            c.why
        );
    }
    for st in &m.stances {
        if let Some(why) = &st.why {
            s += &format!(
                "{:?} stance frames {}–{}: not measured ({why})\n",
                st.side, st.frames[0], st.frames[1]
            );
        }
    }
    // Every double-support method side by side, and their double-support frames alone.
    s += "double-support methods, RMS % BW (vertical, fore-aft, lateral) left | right | double-support frames:\n";
    for (method, e) in &a.methods {
        let r =
            crate::dynamics::verdict::rmse(e, m, a.up, a.progression, &a.right, a.body_weight_n);
        let ds = r.double_support_n.map(|v| v / a.body_weight_n);
        let shown = |v: [f64; 3]| {
            if v.iter().all(|x| x.is_finite()) {
                percent3(v)
            } else {
                "-".into()
            }
        };
        s += &format!(
            "  {:<7}{} {} | {} | {}\n",
            format!("{method:?}").to_lowercase(),
            if *method == a.double_support {
                "*"
            } else {
                " "
            },
            shown(r.left_bw),
            shown(r.right_bw),
            shown(ds)
        );
    }
    s
}

/// The `model` text report.
pub fn model_text(m: &crate::model::pipeline::Model) -> String {
    let b = &m.body;
    let mut s = format!(
        "marker set {}; {:?}, mass {:.1} kg ({:?}), height {:.3} m ({:?})\n",
        m.markerset, b.sex, b.mass_kg, b.mass_source, b.height_m, b.height_source
    );
    for seg in &b.segments {
        let table = match seg.table {
            crate::model::body::SegmentTable::DeLeva1996 => "de Leva",
            crate::model::body::SegmentTable::Vaughan1999 => "Vaughan",
            crate::model::body::SegmentTable::OpenSimModel => "OpenSim model",
        };
        s += &format!(
            "  {:<12} {:>6.2} kg  {:>6.3} m  COM {:.3}  radius {:.3} m  ({table})\n",
            seg.name, seg.mass_kg, seg.length_m, seg.com_from_proximal, seg.radius_m
        );
    }
    for n in m.notes.iter().chain(&b.notes) {
        s += &format!("note: {n}\n");
    }
    s
}

/// The `events` text report from its JSON document.
pub fn events_text(doc: &Value) -> String {
    let mut s = String::new();
    for (name, ev) in doc["methods"].as_object().into_iter().flatten() {
        s += &format!("{name}:\n");
        for side in ["left", "right"] {
            let f = |k: &str| {
                ev[side][k].as_array().map_or(String::new(), |a| {
                    a.iter()
                        .filter_map(Value::as_f64)
                        .map(|t| format!("{t:.3}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
            };
            s += &format!(
                "  {side:<5} heel strike {}\n        toe off     {}\n",
                f("heel_strike"),
                f("toe_off")
            );
        }
    }
    s += &format!("support {}, chosen {}\n", doc["support"], doc["chosen"]);
    s
}

/// The `events --score` text from its JSON document: every time in milliseconds (the trials'
/// rates may differ; the JSON also has the errors in frames of each trial's rate).
pub fn score_text(t: &Value) -> String {
    let trials = t["trials"].as_u64().unwrap_or(0);
    let mut s = format!(
        "reference {}, support {}, {} {}\n",
        t["reference"].as_str().unwrap_or(""),
        t["support"].as_str().unwrap_or(""),
        trials,
        if trials == 1 { "trial" } else { "trials" }
    );
    s += &format!(
        "{:<10} {:>8} {:>8} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
        "method",
        "events",
        "failed",
        "MAE",
        "SD",
        "HS MAE",
        "TO MAE",
        "HS med.",
        "TO med.",
        "SD norm."
    );
    s += &format!(
        "{:<10} {:>8} {:>8} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
        "", "", "", "ms", "ms", "ms", "ms", "ms", "ms", ""
    );
    for r in t["methods"].as_array().into_iter().flatten() {
        let f = |k: &str| r[k].as_f64().map_or("-".to_string(), |v| format!("{v:.1}"));
        s += &format!(
            "{:<10} {:>8} {:>8} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
            r["method"].as_str().unwrap_or(""),
            r["contacts"].as_u64().unwrap_or(0),
            r["failures"].as_u64().unwrap_or(0),
            f("mean_abs_error_ms"),
            f("sd_ms"),
            f("heel_strike_mae_ms"),
            f("toe_off_mae_ms"),
            f("heel_strike_trial_median_ms"),
            f("toe_off_trial_median_ms"),
            r["sd_norm"]
                .as_f64()
                .map_or("-".to_string(), |v| format!("{v:.2}"))
        );
    }
    s += &format!(
        "events: the reference's heel strikes and toe offs; failed: missed or spurious (no match within {} s)\n\
         HS MAE, TO MAE: over every event of every trial; HS med., TO med.: the median of the trials' own MAEs\n",
        crate::events::score::TOLERANCE_S
    );
    let skipped = t["skipped"].as_array().map_or(&[][..], Vec::as_slice);
    if !skipped.is_empty() {
        s += &format!(
            "{} {} not counted:\n",
            skipped.len(),
            if skipped.len() == 1 {
                "capture"
            } else {
                "captures"
            }
        );
        for k in skipped {
            let file = k["file"].as_str().unwrap_or("");
            let why = k["why"].as_str().unwrap_or("");
            // The reason without the file's name again, cut at 160 characters (the JSON keeps
            // it whole: a model's refusal lists every label it saw).
            let why = why.strip_prefix(&format!("{file}: ")).unwrap_or(why);
            let short: String = why.chars().take(160).collect();
            let cut = if short.len() < why.len() { "…" } else { "" };
            s += &format!("  {file}: {short}{cut}\n");
        }
    }
    s
}

/// The `blend` text report from its JSON document.
pub fn blend_text(doc: &Value) -> String {
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mut s = format!(
        "blend of {} trials, weights {}: cycle {:.3} s, speed {:.2} m/s, peak vertical GRF {:.0} N, verdict: {}\n",
        doc["trials"].as_array().map_or(0, Vec::len),
        doc["weights"],
        num(&doc["cycle_s"]),
        num(&doc["speed_m_s"]),
        num(&doc["peak_vertical_grf_n"]),
        doc["verdict"]
    );
    for t in doc["trials"].as_array().into_iter().flatten() {
        s += &format!(
            "  {}: cycle {} s, speed {:.2} m/s, peak vertical GRF {:.0} N\n",
            t["file"],
            t["cycle_s"],
            num(&t["speed_m_s"]),
            num(&t["peak_vertical_grf_n"])
        );
    }
    s
}

/// The `compare` text report from its JSON document.
pub fn compare_text(doc: &Value) -> String {
    format!(
        "RMS difference (vertical, fore-aft, lateral): {} N; GRF scale {}; largest vertical difference {} N = {} kg of body mass; adapted: {}\n",
        doc["rmse_n"], doc["grf_scale"], doc["largest_vertical_difference_n"], doc["equivalent_mass_change_kg"], doc["adapted"]["verdict"]
    )
}

/// The temporal-spatial parameters as a small table, left and right (a dash where a side has
/// no cycle or step to measure).
pub fn tsp_text(t: &crate::events::tsp::TemporalSpatial) -> String {
    use crate::events::tsp::SideTsp;
    type Field = fn(&SideTsp) -> f64;
    let rows: [(&str, Field, usize); 9] = [
        ("speed, m/s", |s| s.speed_m_s, 2),
        ("cadence, steps/min", |s| s.cadence_steps_per_min, 1),
        ("stride length, m", |s| s.stride_length_m, 3),
        ("step length, m", |s| s.step_length_m, 3),
        ("stride time, s", |s| s.stride_time_s, 3),
        ("step time, s", |s| s.step_time_s, 3),
        ("stance, % of cycle", |s| s.stance_pct, 1),
        ("double support, % of cycle", |s| s.double_support_pct, 1),
        ("cycles", |s| s.cycles as f64, 0),
    ];
    let cell = |v: f64, d: usize| {
        if v.is_finite() {
            format!("{v:>8.d$}")
        } else {
            format!("{:>8}", "–")
        }
    };
    let mut s = format!(
        "temporal-spatial parameters (from the events, at the {}):\n  {:<28}{:>8}{:>8}\n",
        t.point, "", "left", "right"
    );
    for (name, f, d) in rows {
        s += &format!(
            "  {name:<28}{}{}\n",
            cell(f(&t.left), d),
            cell(f(&t.right), d)
        );
    }
    s
}

/// The roles a trial's labels play, per role and side, each label with how it was read (the
/// table's spelling or its parts), then the labels that play none and why: `inspect`'s list.
pub fn roles_json(found: &crate::model::landmarks::Found) -> Value {
    let roles: Vec<Value> = role_groups(found)
        .into_iter()
        .map(|(role, side, labels)| {
            json!({
                "role": role,
                "side": side,
                "labels": labels.iter().map(|f| json!({"label": f.label, "how": f.how})).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "roles": roles,
        "unknown": found.unknown.iter().map(|l| json!({
            "label": l,
            "why": crate::model::landmarks::why_unknown(l),
        })).collect::<Vec<_>>(),
        "outputs": found.outputs,
        "empty": found.empty,
    })
}

/// [`roles_json`] as text.
pub fn roles_text(found: &crate::model::landmarks::Found) -> String {
    let mut s = String::from("roles (label: how it was read):\n");
    for (role, side, labels) in role_groups(found) {
        let each: Vec<String> = labels
            .iter()
            .map(|f| format!("{} ({})", f.label, f.how))
            .collect();
        s += &format!("  {role} {side}: {}\n", each.join(", "));
    }
    if !found.unknown.is_empty() {
        s += "labels that play no role:\n";
        for l in &found.unknown {
            s += &format!("  {l}: {}\n", crate::model::landmarks::why_unknown(l));
        }
    }
    if !found.empty.is_empty() {
        s += &format!("labels without a valid sample: {}\n", found.empty.join(" "));
    }
    s
}

/// The found labels grouped by role and side (in the order the roles first appear), best
/// spelling first within a group.
fn role_groups(
    found: &crate::model::landmarks::Found,
) -> Vec<(String, String, Vec<&crate::model::landmarks::FoundLabel>)> {
    let mut out: Vec<(String, String, Vec<&crate::model::landmarks::FoundLabel>)> = Vec::new();
    for f in &found.labels {
        let side = format!("{:?}", f.side).to_lowercase();
        match out.iter_mut().find(|(r, s, _)| *r == f.role && *s == side) {
            Some((_, _, v)) => v.push(f),
            None => out.push((f.role.clone(), side, vec![f])),
        }
    }
    for (_, _, v) in &mut out {
        v.sort_by_key(|f| f.rank);
    }
    out
}
