//! The plots under the 3D view: the curves of the trial's analysis (measured, estimated, the
//! adapted motion's), the hand labels and the current time as lines, the CSV export of the data.

use eframe::egui;
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::app::{App, Tool};
use super::timeline;
use crate::session::{Foot, GaitEvent};

/// Which curves the plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotChoice {
    Grf,
    Knee,
}

/// One curve of the plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub colour: egui::Color32,
    pub points: Vec<[f64; 2]>,
    pub kind: SeriesKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesKind {
    Measured,
    Estimated,
    /// The adapted motion's estimate, frame by frame with the original.
    Adapted,
}

impl App {
    /// The plotted curves: measured (plates), estimated, and the adapted motion's estimate when
    /// the adaptation panel is open.
    pub fn plot_series(&self) -> Vec<Series> {
        let mut out = Vec::new();
        let Some(l) = &self.loaded else { return out };
        let mut push = |name: String, colour, points, kind| {
            out.push(Series {
                name,
                colour,
                points,
                kind,
            })
        };
        let colour = timeline::foot_colour;
        let side_name = |side: Foot| side.name();
        let analysed = l.analysis.as_ref().and_then(|a| a.as_ref().ok());
        let adapted = self
            .adaptation
            .adapted()
            .filter(|_| self.tool == Tool::Adaptation && self.adaptation.curves);
        // The adapted motion frame by frame with the original (its clock differs with speed).
        let frame_aligned = |a: &crate::dynamics::analysis::Analysis, v: &[f64]| -> Vec<[f64; 2]> {
            a.time_s.iter().zip(v).map(|(t, y)| [*t, *y]).collect()
        };
        match self.plot {
            PlotChoice::Grf => {
                let source = if l.trial.ground_reactions.is_empty() {
                    l.forces.as_ref()
                } else {
                    Some(&l.trial)
                };
                let plates_without_feet =
                    source.is_some_and(|s| s.ground_reactions.iter().any(|g| g.side.is_none()));
                if let (true, Some(a), Some(m)) = (
                    plates_without_feet,
                    analysed,
                    analysed.and_then(|a| a.measured.as_ref()),
                ) {
                    // Plates: the reactions as the analysis assigned them to the feet.
                    for (side, f) in [(Foot::Left, &m.left), (Foot::Right, &m.right)] {
                        let pts = a
                            .time_s
                            .iter()
                            .zip(f.iter())
                            .map(|(t, v)| [*t, v.dot(a.up)])
                            .collect();
                        push(
                            format!("measured {} (plates)", side_name(side)),
                            colour(side),
                            pts,
                            SeriesKind::Measured,
                        );
                    }
                } else if let Some(src) = source {
                    let up = src.vertical_axis.unit();
                    for g in &src.ground_reactions {
                        let step = (g.rate_hz / 200.0).max(1.0) as usize;
                        let pts = (0..g.len())
                            .step_by(step)
                            .map(|i| [g.time_s(i), g.force_n[i].dot(up)])
                            .collect();
                        let (name, c) = match g.side {
                            Some(crate::trial::Side::Left) => {
                                (format!("measured left ({})", g.name), colour(Foot::Left))
                            }
                            Some(crate::trial::Side::Right) => {
                                (format!("measured right ({})", g.name), colour(Foot::Right))
                            }
                            _ => (format!("measured {}", g.name), egui::Color32::LIGHT_GRAY),
                        };
                        push(name, c, pts, SeriesKind::Measured);
                    }
                }
                if let Some(a) = analysed {
                    for (side, f) in [
                        (Foot::Left, &a.estimate.left_n),
                        (Foot::Right, &a.estimate.right_n),
                    ] {
                        let v: Vec<f64> = f.iter().map(|v| v.dot(a.up)).collect();
                        push(
                            format!("estimated {}", side_name(side)),
                            colour(side),
                            frame_aligned(a, &v),
                            SeriesKind::Estimated,
                        );
                    }
                    if let Some(ad) = adapted {
                        let r = &ad.analysis;
                        for (side, f) in [
                            (Foot::Left, &r.estimate.left_n),
                            (Foot::Right, &r.estimate.right_n),
                        ] {
                            let v: Vec<f64> = f.iter().map(|v| v.dot(r.up)).collect();
                            push(
                                format!("adapted {}", side_name(side)),
                                adapted_colour(side),
                                frame_aligned(a, &v),
                                SeriesKind::Adapted,
                            );
                        }
                    }
                }
            }
            PlotChoice::Knee => {
                if let Some(a) = analysed {
                    let (el, er) = &a.moments_estimated;
                    for (side, m) in [(Foot::Left, el), (Foot::Right, er)] {
                        push(
                            format!("knee, estimated GRF, {}", side_name(side)),
                            colour(side),
                            frame_aligned(a, &m.knee),
                            SeriesKind::Estimated,
                        );
                    }
                    if let Some((ml, mr)) = &a.moments_measured {
                        for (side, m) in [(Foot::Left, ml), (Foot::Right, mr)] {
                            push(
                                format!("knee, measured GRF, {}", side_name(side)),
                                colour(side),
                                frame_aligned(a, &m.knee),
                                SeriesKind::Measured,
                            );
                        }
                    }
                    if let Some(ad) = adapted {
                        let (al, ar) = &ad.analysis.moments_estimated;
                        for (side, m) in [(Foot::Left, al), (Foot::Right, ar)] {
                            push(
                                format!("knee, adapted, {}", side_name(side)),
                                adapted_colour(side),
                                frame_aligned(a, &m.knee),
                                SeriesKind::Adapted,
                            );
                        }
                    }
                }
            }
        }
        out
    }

    pub(super) fn export_csv(&mut self) {
        let series = self.plot_series();
        let mut text = String::from("series,time_s,value\n");
        for c in &series {
            for p in &c.points {
                text += &format!("{},{},{}\n", c.name, p[0], p[1]);
            }
        }
        self.save_dialog("locoproof-plot.csv", text.as_bytes());
    }

    pub(super) fn grf_plot_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.plot, PlotChoice::Grf, "vertical GRF");
            ui.selectable_value(
                &mut self.plot,
                PlotChoice::Knee,
                "knee moment (extension +)",
            );
            if ui.button("Export CSV…").clicked() {
                self.export_csv();
            }
        });
        let series = self.plot_series();
        let Some(l) = &self.loaded else { return };
        let ui_text_colour = ui.visuals().strong_text_color();
        let y_label = if self.plot == PlotChoice::Grf {
            "vertical GRF (N)"
        } else {
            "knee moment (N·m)"
        };
        // On a software renderer the plot is the costliest part of the frame, and what it costs is
        // layers drawn over each other: its background, the grid lines and the legend's
        // translucent box over the curves. Measured on llvmpipe at 1280×800: no background −9 ms,
        // a 1-2-5 grid 40 px apart instead of egui_plot's decades 20 px apart −5 ms, an opaque
        // legend −2 ms.
        Plot::new("grf")
            .legend(Legend::default().background_alpha(1.0))
            .show_background(false)
            .grid_spacing(40.0..=300.0)
            .x_grid_spacer(nice_grid)
            .y_grid_spacer(nice_grid)
            .x_axis_label("time (s)")
            .y_axis_label(y_label)
            .show(ui, |plot| {
                for c in series {
                    // Estimated: thick, in the foot's colour; measured: thin and lighter;
                    // adapted: thick, in the ghost's colours.
                    let line = Line::new(c.name, PlotPoints::from(c.points));
                    plot.line(match c.kind {
                        SeriesKind::Estimated => line.color(c.colour).width(2.5),
                        // Thinner than the estimate, so both show where they coincide.
                        SeriesKind::Adapted => line.color(c.colour).width(1.5),
                        SeriesKind::Measured => line
                            .color(c.colour.lerp_to_gamma(egui::Color32::WHITE, 0.55))
                            .width(1.2),
                    });
                }
                // The hand labels in the feet's colours: solid for heel strikes, dashed for toe
                // offs (unnamed, so that they stay out of the legend).
                for label in l.labels.labels() {
                    let style = match label.event {
                        GaitEvent::HeelStrike => LineStyle::Solid,
                        GaitEvent::ToeOff => LineStyle::dashed_loose(),
                    };
                    plot.vline(
                        VLine::new("", label.time_s)
                            .color(timeline::foot_colour(label.side))
                            .style(style),
                    );
                }
                plot.vline(VLine::new("", self.time_s).color(ui_text_colour));
            });
    }
}

/// Grid marks at the smallest 1-2-5 step (…, 0.2, 0.5, 1, 2, 5, …) at least the plot's minimum
/// spacing apart, with thicker lines on the next power of ten.
fn nice_grid(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let base = input.base_step_size;
    if !(base.is_finite() && base > 0.0) {
        return Vec::new();
    }
    let decade = 10f64.powf(base.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|s| *s >= base)
        .unwrap_or(10.0 * decade);
    // Thick lines on the next power of ten (every 10, 5 or 2 steps).
    let major = decade * 10.0;
    let (lo, hi) = input.bounds;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|i| {
            let value = i as f64 * step;
            let on_major = (value / major - (value / major).round()).abs() < 1e-9;
            egui_plot::GridMark {
                value,
                step_size: if on_major { major } else { step },
            }
        })
        .collect()
}

/// The adapted curves' colours: the ghost's cyan for the left foot, a light yellow for the
/// right (distinct from the feet's blue and orange).
pub fn adapted_colour(side: Foot) -> egui::Color32 {
    match side {
        Foot::Left => egui::Color32::from_rgb(120, 235, 235),
        Foot::Right => egui::Color32::from_rgb(245, 225, 110),
    }
}

#[cfg(test)]
mod tests {
    use super::nice_grid;

    /// 1-2-5 steps from the minimum spacing, thick lines on round values, nothing for a
    /// degenerate axis.
    #[test]
    fn nice_grid_steps() {
        let marks = nice_grid(egui_plot::GridInput {
            bounds: (-30.0, 830.0),
            base_step_size: 175.0,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [0.0, 200.0, 400.0, 600.0, 800.0]);
        assert_eq!(marks[0].step_size, 1000.0);
        assert_eq!(marks[1].step_size, 200.0);
        let marks = nice_grid(egui_plot::GridInput {
            bounds: (0.0, 2.6),
            base_step_size: 0.3,
        });
        assert_eq!(marks.len(), 6, "{marks:?}");
        assert!((marks[1].value - 0.5).abs() < 1e-12 && marks[1].step_size == 0.5);
        assert_eq!(marks[2].step_size, 1.0);
        assert!(nice_grid(egui_plot::GridInput {
            bounds: (0.0, 1.0),
            base_step_size: 0.0,
        })
        .is_empty());
    }
}
