//! The adaptation panel: the six parameters of [`crate::adapt`] as sliders, applied together
//! ([`adapt::adapt_all`], in [`adapt::CHAIN_ORDER`]) to the analysed trial, the adapted motion
//! analysed again ([`adapt::analyze_adapted`]: the original's events, no plates) and compared
//! with the original ([`adapt::compare`]): RMS per GRF component, peak, GRF factor, limb-COG
//! distance, and the adapted motion's own verdict. The window draws the adapted skeleton as a
//! ghost over the original and its curves on the plots, frame by frame with the original.

use std::time::Instant;

use eframe::egui;

use crate::adapt::{self, Param, SweepValue};
use crate::dynamics::analysis::{Analysis, AnalysisOptions};
use crate::trial::Trial;

/// The slider range of each parameter (the paper's figures 5–11; `dof` is 38 or 26).
pub fn range(p: Param) -> std::ops::RangeInclusive<f64> {
    match p {
        Param::Scale => 0.5..=2.0,
        Param::FemurTibia => 0.6..=1.3,
        Param::Dof => 26.0..=38.0,
        Param::StepLength => 0.6..=1.3,
        Param::Style => 0.8..=1.15,
        Param::Speed => 0.67..=1.33,
    }
}

/// What the slider of a parameter says.
fn describe(p: Param) -> &'static str {
    match p {
        Param::Scale => "scale s",
        Param::FemurTibia => "femur/tibia ×",
        Param::Dof => "dof",
        Param::StepLength => "step length α",
        Param::Style => "style θ",
        Param::Speed => "speed γ",
    }
}

fn help(p: Param) -> &'static str {
    match p {
        Param::Scale => "every centre scaled about the floor under the pelvis; mass × s²",
        Param::FemurTibia => {
            "thigh/shank length ratio × this factor, leg length kept (1: no change)"
        }
        Param::Dof => "the mechanical chain: 38 (spherical knees, ankles, elbows) or 26 (pins)",
        Param::StepLength => "fore-aft excursions of the legs from the pelvis × α, same timing",
        Param::Style => "erect percentile (pelvis height / leg length) × θ, feet kept",
        Param::Speed => "the motion played γ times faster",
    }
}

/// The adapted motion, analysed, and its comparison with the original.
pub struct Adaptation {
    /// The parameters applied, in order (none: the original run through the same path).
    pub applied: Vec<(Param, f64)>,
    pub analysis: Analysis,
    pub comparison: SweepValue,
    /// With the 26-dof chain: the same motion with the 38-dof chain rebuilt instead, against
    /// which the paper compares the structures (figure 8); the rebuild alone already differs
    /// from the measured centres.
    pub versus_38_dof: Option<SweepValue>,
    /// The original's peak vertical GRF (both feet, estimated), N.
    pub original_peak_n: f64,
    /// Wall time of the adaptation and its analysis, ms.
    pub compute_ms: f64,
}

pub struct AdaptPanel {
    /// The value of every parameter, in [`adapt::CHAIN_ORDER`].
    pub values: [(Param, f64); 6],
    /// The original's femur/tibia ratio (shown; the slider multiplies it).
    pub original_ratio: f64,
    /// Draw the adapted skeleton over the original.
    pub ghost: bool,
    /// Draw the adapted curves on the plots.
    pub curves: bool,
    pub result: Option<Result<Adaptation, String>>,
    computed_for: Option<u64>,
    dirty: bool,
}

impl Default for AdaptPanel {
    fn default() -> Self {
        AdaptPanel {
            values: adapt::CHAIN_ORDER.map(|p| (p, p.identity())),
            original_ratio: f64::NAN,
            ghost: true,
            curves: true,
            result: None,
            computed_for: None,
            dirty: true,
        }
    }
}

impl AdaptPanel {
    pub fn value(&self, p: Param) -> f64 {
        self.values
            .iter()
            .find(|(q, _)| *q == p)
            .map_or(f64::NAN, |(_, v)| *v)
    }

    /// Sets one parameter (as its slider does); recomputed at the next [`Self::refresh`].
    pub fn set(&mut self, p: Param, v: f64) {
        if let Some(slot) = self.values.iter_mut().find(|(q, _)| *q == p) {
            slot.1 = v;
            self.dirty = true;
        }
    }

    /// Every parameter back to the value that leaves the motion unchanged.
    pub fn reset(&mut self) {
        for (p, v) in &mut self.values {
            *v = p.identity();
        }
        self.dirty = true;
    }

    /// The parameters that change the motion, in the order they are applied.
    pub fn chain(&self) -> Vec<(Param, f64)> {
        self.values
            .iter()
            .copied()
            .filter(|&(p, v)| v != p.identity())
            .collect()
    }

    pub fn adapted(&self) -> Option<&Adaptation> {
        self.result.as_ref().and_then(|r| r.as_ref().ok())
    }

    /// Recomputes the adapted analysis when a value or the original analysis (`generation`)
    /// changed. `true` when it recomputed.
    pub fn refresh(
        &mut self,
        trial: &Trial,
        original: Option<&Analysis>,
        opts: &AnalysisOptions,
        generation: u64,
    ) -> bool {
        if self.computed_for != Some(generation) {
            if let Some(a) = original {
                self.original_ratio = adapt::femur_tibia_ratio(&a.model);
            }
            self.dirty = true;
        }
        if !self.dirty {
            return false;
        }
        self.computed_for = Some(generation);
        self.dirty = false;
        let Some(original) = original else {
            self.result = Some(Err("no analysis of the trial to adapt".into()));
            return true;
        };
        let started = Instant::now();
        let chain = self.chain();
        let mut aopts = opts.clone();
        // As in a sweep: the adapted motions keep the original's mass (scale changes it).
        aopts.model.subject.mass_kg = Some(original.model.body.mass_kg);
        let run = |steps: &[(Param, f64)]| {
            adapt::adapt_all(
                &original.model,
                trial,
                steps,
                &aopts,
                original.up,
                original.progression,
            )
            .map_err(|e| e.to_string())
            .and_then(|a| adapt::analyze_adapted(original, a, &aopts).map_err(|e| e.to_string()))
        };
        let computed = run(&chain).and_then(|(r, clamped)| {
            let versus_38_dof = if chain.contains(&(Param::Dof, 26.0)) {
                let with_38: Vec<(Param, f64)> = chain
                    .iter()
                    .map(|&(p, v)| if p == Param::Dof { (p, 38.0) } else { (p, v) })
                    .collect();
                let (r38, _) = run(&with_38)?;
                Some(adapt::compare(&r38, &r, 26.0, clamped))
            } else {
                None
            };
            Ok((r, clamped, versus_38_dof))
        });
        self.result = Some(computed.map(|(r, clamped, versus_38_dof)| {
            let value = chain.first().map_or(1.0, |c| c.1);
            let comparison = adapt::compare(original, &r, value, clamped);
            let original_peak_n = adapt::compare(original, original, 1.0, 0).peak_vertical_grf_n;
            Adaptation {
                applied: chain,
                analysis: r,
                comparison,
                versus_38_dof,
                original_peak_n,
                compute_ms: started.elapsed().as_secs_f64() * 1e3,
            }
        }));
        true
    }

    /// The panel: the sliders, the overlay switches, the comparison with the original.
    pub fn ui(&mut self, ui: &mut egui::Ui, original: Option<&Analysis>) {
        ui.strong("Adaptation");
        ui.label(
            egui::RichText::new(
                "All parameters apply together, in the order listed; the adapted motion is analysed again (with the original's events, no plates).",
            )
            .small()
            .weak(),
        );
        let ratio = self.original_ratio;
        let mut changed = false;
        ui.spacing_mut().slider_width = (ui.available_width() - 170.0).clamp(120.0, 240.0);
        for (p, v) in &mut self.values {
            if *p == Param::Dof {
                ui.horizontal(|ui| {
                    changed |= ui.radio_value(v, 38.0, "38 dof").changed();
                    changed |= ui.radio_value(v, 26.0, "26 dof").changed();
                })
                .response
                .on_hover_text(help(*p));
            } else {
                // Shown rounded, kept exact.
                let decimals = 2;
                // The range always holds the value applied (`--adapt speed=1.5` beyond the
                // paper's 0.67–1.33), and the slider never moves a value to its ends.
                let r = range(*p);
                let shown = r.start().min(*v)..=r.end().max(*v);
                let slider = egui::Slider::new(v, shown)
                    .clamping(egui::SliderClamping::Never)
                    .custom_formatter(move |x, _| format!("{x:.decimals$}"))
                    .text(describe(*p));
                changed |= ui.add(slider).on_hover_text(help(*p)).changed();
                if *p == Param::Scale {
                    let rule = match original.map(|a| a.model.body.mass_kg) {
                        Some(m) if m.is_finite() => format!(
                            "mass scales as s² (height as s at a constant body-mass index): {m:.1} kg × {:.2}² = {:.1} kg",
                            *v,
                            m * *v * *v
                        ),
                        _ => "mass scales as s² (height as s at a constant body-mass index)".to_string(),
                    };
                    ui.label(egui::RichText::new(rule).small().weak());
                }
            }
        }
        let factor = self.value(Param::FemurTibia);
        ui.label(
            egui::RichText::new(format!(
                "femur/tibia of the original: {ratio:.3}; adapted: {:.3}",
                ratio * factor
            ))
            .small()
            .weak(),
        );
        ui.horizontal(|ui| {
            if ui.button("Reset (original motion)").clicked() {
                self.reset();
            }
            ui.checkbox(&mut self.ghost, "ghost skeleton");
            ui.checkbox(&mut self.curves, "adapted curves");
        });
        if changed {
            self.dirty = true;
        }
        ui.separator();
        match &self.result {
            None => {}
            Some(Err(e)) => {
                ui.colored_label(
                    egui::Color32::LIGHT_RED,
                    super::plain(&format!("adaptation failed: {e}")),
                );
            }
            Some(Ok(a)) => result_ui(ui, a, original),
        }
    }
}

/// What the adaptation gave: the values applied, the verdicts, the physics checks that fail,
/// the comparison with the original, and every check.
fn result_ui(ui: &mut egui::Ui, a: &Adaptation, original: Option<&Analysis>) {
    let c = &a.comparison;
    let applied = if a.applied.is_empty() {
        "none (the original through the same path)".to_string()
    } else {
        a.applied
            .iter()
            .map(|(p, v)| format!("{} {v:.3}", p.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    ui.label(format!("applied: {applied}"));
    ui.label(
        egui::RichText::new(format!("adapted and analysed in {:.2} ms", a.compute_ms))
            .small()
            .weak(),
    );
    let colour = |verdict: &str| {
        if verdict == "valid" {
            egui::Color32::LIGHT_GREEN
        } else {
            egui::Color32::from_rgb(255, 170, 90)
        }
    };
    if let Some(o) = original {
        ui.colored_label(
            colour(o.validation.verdict.name()),
            format!("original verdict: {}", o.validation.verdict),
        );
    }
    ui.colored_label(
        colour(c.verdict.name()),
        format!("adapted verdict: {}", c.verdict),
    );
    failing_physics_ui(ui, a);
    comparison_ui(ui, a);
    ui.label(
        egui::RichText::new(
            "RMS over the normalised time, both feet. With 26 dof, also against the same motion rebuilt on the 38-dof chain (the paper's figure 8): the rebuild alone differs from the measured centres.",
        )
        .small()
        .weak(),
    );
    for check in &a.analysis.validation.checks {
        let mark = if check.passed() { "ok  " } else { "FAIL" };
        ui.label(super::plain(&format!("{mark} {}", check.name)))
            .on_hover_text(super::plain(&check.detail));
    }
}

/// The laws the adapted motion breaks, by name: where an adaptation stops being physical.
fn failing_physics_ui(ui: &mut egui::Ui, a: &Adaptation) {
    let failing: Vec<&crate::dynamics::verdict::Check> = a
        .analysis
        .validation
        .checks
        .iter()
        .filter(|k| {
            k.family() == crate::dynamics::verdict::Family::Physics
                && k.status == crate::dynamics::verdict::Status::Fail
        })
        .collect();
    if failing.is_empty() {
        let physics = || {
            a.analysis
                .validation
                .checks
                .iter()
                .filter(|k| k.family() == crate::dynamics::verdict::Family::Physics)
        };
        ui.label(format!(
            "adapted physics: no check fails ({} pass, {} cannot judge)",
            physics().filter(|k| k.passed()).count(),
            physics().filter(|k| !k.passed()).count()
        ));
    } else {
        ui.colored_label(
            egui::Color32::from_rgb(255, 170, 90),
            format!(
                "adapted physics fails: {}",
                failing
                    .iter()
                    .map(|k| k.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        for k in &failing {
            ui.label(
                egui::RichText::new(format!(
                    "  {}: {}{} (bound {})",
                    k.id,
                    k.name,
                    k.value.map_or(String::new(), |v| format!(", {v:.3}")),
                    k.bound
                ))
                .small(),
            );
        }
    }
}

/// The adapted motion against the original: GRF differences, peaks, mass, reach, events.
fn comparison_ui(ui: &mut egui::Ui, a: &Adaptation) {
    let c = &a.comparison;
    egui::Grid::new("adapt_comparison")
        .num_columns(2)
        .spacing([10.0, 2.0])
        // No stripes: their fills under the text cost 4–6 ms a frame on a software renderer.
        .striped(false)
        .show(ui, |ui| {
            let mut row = |k: &str, v: String| {
                ui.label(k);
                ui.monospace(v);
                ui.end_row();
            };
            row(
                "GRF RMS vs original (N)",
                format!(
                    "vert {:.1}  fore-aft {:.1}  lat {:.1}",
                    c.rmse_n[0], c.rmse_n[1], c.rmse_n[2]
                ),
            );
            row(
                "peak vertical GRF (N)",
                format!("{:.0} → {:.0}", a.original_peak_n, c.peak_vertical_grf_n),
            );
            if let Some(v) = &a.versus_38_dof {
                row(
                    "RMS vs the 38-dof rebuild (N)",
                    format!(
                        "vert {:.1}  fore-aft {:.1}  lat {:.1}",
                        v.rmse_n[0], v.rmse_n[1], v.rmse_n[2]
                    ),
                );
            }
            row("GRF factor k (F ≈ k·F₀)", format!("{:.3}", c.grf_scale));
            row("mass (kg)", format!("{:.1}", c.mass_kg));
            row(
                "limb-COG distance (m)",
                if c.limb_cog_distance_m.is_finite() {
                    format!("{:.4}", c.limb_cog_distance_m)
                } else {
                    "–".into()
                },
            );
            let frames = a.analysis.time_s.len();
            row(
                "legs out of reach (stretched)",
                format!(
                    "{} leg-frames of {} (2 legs × {frames} frames{})",
                    c.clamped_frames,
                    2 * frames * a.applied.len().max(1),
                    if a.applied.len() > 1 {
                        format!(", summed over the {} steps", a.applied.len())
                    } else {
                        String::new()
                    }
                ),
            );
            row(
                "events (adapted)",
                format!(
                    "{} by {}",
                    a.analysis.events.count(),
                    a.analysis.events_method
                ),
            );
        });
}
