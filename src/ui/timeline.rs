//! The label track under the time controls: one row per foot, a mark per label (a solid line
//! with a filled triangle at the top of the row for a heel strike, a dashed line with a hollow
//! triangle at the bottom for a toe off), the current time as a vertical line.
//!
//! Clicking or dragging on the track moves the current time; dragging a mark moves its label
//! (snapped to a point frame) and the current time with it, so the 3D view shows the pose at
//! the label while it moves.
//!
//! Under the feet's rows, when the trial has them: the file's own events (a diamond in the
//! foot's colour, grey for a general event; distinct from the hand labels' triangles) and the
//! force plates' contacts (a bar from contact to lift-off, named by its plate). More labels
//! than [`MAX_MARKS`] are drawn as one hairline per pixel column, without dragging (200,000
//! labels would otherwise be 200,000 widgets and overflow the renderer's buffers).

use eframe::egui::{self, Color32, Pos2, Rect, Sense, Shape, Stroke, Vec2};

use super::labels::LabelBook;
use super::scene::{LEFT, RIGHT};
use crate::session::{Foot, GaitEvent};

const ROW_HEIGHT: f32 = 22.0;
const AXIS_HEIGHT: f32 = 14.0;
/// Room for the row names left of the time axis (shared by the label and detector tracks, so
/// that their time axes line up).
const GUTTER: f32 = 72.0;
/// Height of one method's row on the detector track.
const DETECTOR_ROW_HEIGHT: f32 = 16.0;
const MARK_HALF_WIDTH: f32 = 6.0;
/// Height of the file-events and plates rows.
const EXTRA_ROW_HEIGHT: f32 = 14.0;
/// More labels than this are drawn as a density of hairlines, without dragging.
pub const MAX_MARKS: usize = 2000;

pub fn foot_colour(side: Foot) -> Color32 {
    let c = match side {
        Foot::Left => LEFT,
        Foot::Right => RIGHT,
    };
    Color32::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// Colours of plates that no foot was given to (distinct from the feet's blue and orange).
const PLATE_COLOURS: [Color32; 4] = [
    Color32::from_rgb(90, 200, 120),
    Color32::from_rgb(190, 140, 235),
    Color32::from_rgb(230, 200, 90),
    Color32::from_rgb(120, 210, 220),
];

/// The colour of a plate that no foot was given to, by its place among the trial's series (the
/// same on the plot and the track).
pub fn plate_colour(series: usize) -> Color32 {
    PLATE_COLOURS[series % PLATE_COLOURS.len()]
}

/// Maps times in `t0..=t1` to x in `x0..=x1`.
#[derive(Clone, Copy)]
struct Axis {
    t0: f64,
    t1: f64,
    x0: f32,
    x1: f32,
}

impl Axis {
    fn x(&self, t: f64) -> f32 {
        let span = (self.t1 - self.t0).max(1e-9);
        self.x0 + ((t - self.t0) / span) as f32 * (self.x1 - self.x0)
    }
    fn t(&self, x: f32) -> f64 {
        let span = (self.t1 - self.t0).max(1e-9);
        (self.t0 + f64::from((x - self.x0) / (self.x1 - self.x0).max(1.0)) * span)
            .clamp(self.t0, self.t1)
    }
}

/// A tick step (s) that leaves at least `min_px` between ticks.
fn tick_step(span_s: f64, width_px: f32, min_px: f32) -> f64 {
    for step in [
        0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0,
    ] {
        if (step / span_s.max(1e-9)) as f32 * width_px >= min_px {
            return step;
        }
    }
    120.0
}

/// What the user did on the track.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrackOutput {
    /// The new current time, when the user scrubbed or is moving a mark.
    pub seek_s: Option<f64>,
    /// A label whose drag ended, where it ended (already saved).
    pub moved: Option<crate::session::Label>,
}

/// The rows under the label track's two feet: the file's events, the plates' contacts, the
/// bouts (each left out when empty).
#[derive(Clone, Copy)]
pub struct ExtraRows<'a> {
    pub file_events: &'a [crate::trial::Event],
    pub contacts: &'a [super::facts::PlateContact],
    pub bouts: &'a [crate::dynamics::bouts::Bout],
    /// Where the model's landmarks are missing, with the frames' times.
    pub gaps: GapRows<'a>,
}

/// The landmarks' gaps and the trial's clock (frame → s) for the gaps row.
#[derive(Clone, Copy)]
pub struct GapRows<'a> {
    pub spans: &'a [super::facts::GapSpan],
    pub first_frame_time_s: f64,
    pub rate_hz: f64,
}

/// Draws the track and handles its input. `snap` puts a time on the nearest point frame.
pub fn label_track_ui(
    ui: &mut egui::Ui,
    book: &mut LabelBook,
    (t0, t1): (f64, f64),
    now_s: f64,
    snap: &dyn Fn(f64) -> f64,
    rows: ExtraRows,
) -> TrackOutput {
    let ExtraRows {
        file_events,
        contacts,
        bouts,
        gaps,
    } = rows;
    let width = ui.available_width().max(200.0);
    let extra_rows = usize::from(!file_events.is_empty())
        + usize::from(!contacts.is_empty())
        + usize::from(!bouts.is_empty())
        + usize::from(!gaps.spans.is_empty());
    let (rect, background) = ui.allocate_exact_size(
        Vec2::new(
            width,
            2.0 * ROW_HEIGHT + extra_rows as f32 * EXTRA_ROW_HEIGHT + AXIS_HEIGHT,
        ),
        Sense::click_and_drag(),
    );
    let axis = Axis {
        t0,
        t1: t1.max(t0 + 1e-6),
        x0: rect.left() + GUTTER,
        x1: rect.right() - 8.0,
    };
    let rows = [
        (
            Foot::Left,
            Rect::from_min_size(rect.min, Vec2::new(width, ROW_HEIGHT)),
        ),
        (
            Foot::Right,
            Rect::from_min_size(
                rect.min + Vec2::new(0.0, ROW_HEIGHT),
                Vec2::new(width, ROW_HEIGHT),
            ),
        ),
    ];
    let visuals = ui.visuals().clone();
    let painter = ui.painter_at(rect);
    let text_colour = visuals.text_color();
    let weak = visuals.weak_text_color();

    // Rows, their names, the time axis.
    feet_rows(&painter, &rows, &axis, &visuals);
    let id = ui.make_persistent_id("label_track");
    let axis_y = extra_rows_ui(
        ui,
        &painter,
        (Pos2::new(rect.left(), rect.top() + 2.0 * ROW_HEIGHT), width),
        &axis,
        &ExtraRows {
            file_events,
            contacts,
            bouts,
            gaps,
        },
        id,
    );
    time_axis(&painter, rect.left(), &axis, axis_y, weak);

    // Marks: interactive areas registered after the background, so they win the hover.
    let dense = book.labels().len() > MAX_MARKS;
    let mut out = if dense {
        density_marks(&painter, &rows, &axis, book.labels());
        TrackOutput::default()
    } else {
        marks_ui(ui, &painter, &rows, &axis, book, snap, id)
    };

    // Current time.
    let x_now = axis.x(now_s);
    if dense {
        painter.text(
            Pos2::new(axis.x1, rect.top() + 2.0),
            egui::Align2::RIGHT_TOP,
            format!(
                "{}: drawn as density, drag disabled",
                super::count(book.labels().len(), "label", None)
            ),
            egui::FontId::proportional(10.0),
            weak,
        );
    }
    painter.line_segment(
        [Pos2::new(x_now, rect.top()), Pos2::new(x_now, axis_y)],
        Stroke::new(1.5, text_colour),
    );

    // Scrubbing on the empty track.
    if background.clicked() || background.dragged() {
        if let Some(p) = background.interact_pointer_pos() {
            out.seek_s = Some(snap(axis.t(p.x)));
        }
    }
    background.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, "label track"));
    out
}

/// The feet's rows: a hairline under each, and its name.
fn feet_rows(
    painter: &egui::Painter,
    rows: &[(Foot, Rect); 2],
    axis: &Axis,
    visuals: &egui::Visuals,
) {
    for (side, row) in rows {
        let inner =
            Rect::from_x_y_ranges(axis.x0..=axis.x1, row.y_range()).shrink2(Vec2::new(0.0, 1.0));
        // A hairline under the row, not a fill (see the detector track).
        painter.line_segment(
            [inner.left_bottom(), inner.right_bottom()],
            visuals.widgets.noninteractive.bg_stroke,
        );
        painter.text(
            Pos2::new(row.left() + 4.0, row.center().y),
            egui::Align2::LEFT_CENTER,
            side.name(),
            egui::FontId::proportional(12.0),
            foot_colour(*side),
        );
    }
}

/// The rows under the feet's (each left out when empty), from `top_left`; returns the y of the
/// time axis under them.
fn extra_rows_ui(
    ui: &mut egui::Ui,
    painter: &egui::Painter,
    (top_left, width): (Pos2, f32),
    axis: &Axis,
    rows: &ExtraRows,
    id: egui::Id,
) -> f32 {
    let weak = ui.visuals().weak_text_color();
    let ExtraRows {
        file_events,
        contacts,
        bouts,
        gaps,
    } = *rows;
    let mut extra_top = top_left.y;
    let row_at =
        |y: f32| Rect::from_min_size(Pos2::new(top_left.x, y), Vec2::new(width, EXTRA_ROW_HEIGHT));
    if !file_events.is_empty() {
        file_events_row_ui(
            ui,
            painter,
            row_at(extra_top),
            axis,
            file_events,
            id.with("file"),
        );
        extra_top += EXTRA_ROW_HEIGHT;
    }
    if !contacts.is_empty() {
        contacts_row(painter, row_at(extra_top), axis, contacts, weak);
        extra_top += EXTRA_ROW_HEIGHT;
    }
    if !bouts.is_empty() {
        bouts_row(
            ui,
            painter,
            row_at(extra_top),
            axis,
            bouts,
            id.with("bouts"),
        );
        extra_top += EXTRA_ROW_HEIGHT;
    }
    if !gaps.spans.is_empty() {
        gaps_row(ui, painter, row_at(extra_top), axis, gaps, id.with("gaps"));
        extra_top += EXTRA_ROW_HEIGHT;
    }
    extra_top
}

/// Filled gaps' colour (the spline's samples: amber) and missing ones' (no value: red).
const GAP_FILLED: Color32 = Color32::from_rgb(215, 160, 60);
const GAP_MISSING: Color32 = Color32::from_rgb(215, 80, 70);

/// The gaps: where a landmark the model needs has no sample in the file, a bar per run (amber
/// where the spline filled it, red where it stays missing), its landmark and frames on hover (a
/// click moves in time there, as on the rest of the track).
fn gaps_row(
    ui: &egui::Ui,
    painter: &egui::Painter,
    row: Rect,
    axis: &Axis,
    gaps: GapRows,
    id: egui::Id,
) {
    painter.text(
        Pos2::new(row.left() + 4.0, row.center().y),
        egui::Align2::LEFT_CENTER,
        "gaps",
        egui::FontId::proportional(10.0),
        ui.visuals().weak_text_color(),
    );
    let time = |f: usize| gaps.first_frame_time_s + f as f64 / gaps.rate_hz.max(1e-9);
    for (i, g) in gaps.spans.iter().enumerate() {
        // A span covers its frames' whole sample periods (a one-frame gap is not zero wide).
        let (t0, t1) = (time(g.frames[0]), time(g.frames[1] + 1));
        if t1 < axis.t0 || t0 > axis.t1 {
            continue;
        }
        let (a, z) = (axis.x(t0.max(axis.t0)), axis.x(t1.min(axis.t1)));
        let bar =
            Rect::from_x_y_ranges(a..=z.max(a + 2.0), row.y_range()).shrink2(Vec2::new(0.0, 3.0));
        painter.rect_filled(bar, 1.0, if g.filled { GAP_FILLED } else { GAP_MISSING });
        let frames = g.frames[1] - g.frames[0] + 1;
        // Its words, made only when asked for (hovered, or read by the accessibility tree).
        let what = || {
            let shown: Vec<&str> = g.labels.iter().take(8).map(String::as_str).collect();
            let more = g.labels.len().saturating_sub(shown.len());
            format!(
                "{} {}, frames {}–{} ({:.3}–{:.3} s): {} {}{}",
                frames,
                if frames == 1 { "frame" } else { "frames" },
                g.frames[0],
                g.frames[1],
                t0,
                t1,
                if g.filled {
                    "filled by the spline:"
                } else {
                    "missing (the centres on them have no value):"
                },
                shown.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            )
        };
        let resp = ui.interact(bar, id.with(i), Sense::hover());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, what()));
        if resp.hovered() {
            resp.on_hover_text(what());
        }
    }
}

/// The time axis at `axis_y`: ticks at a step that leaves room for their labels, and its unit
/// at `left`.
fn time_axis(painter: &egui::Painter, left: f32, axis: &Axis, axis_y: f32, weak: Color32) {
    let (t0, t1) = (axis.t0, axis.t1);
    let step = tick_step(t1 - t0, axis.x1 - axis.x0, 64.0);
    let mut t = (t0 / step).ceil() * step;
    while t <= t1 + 1e-9 {
        let x = axis.x(t);
        painter.line_segment(
            [Pos2::new(x, axis_y), Pos2::new(x, axis_y + 3.0)],
            Stroke::new(1.0, weak),
        );
        painter.text(
            Pos2::new(x, axis_y + 3.0),
            egui::Align2::CENTER_TOP,
            crate::plot::tick_label(t, step),
            egui::FontId::proportional(10.0),
            weak,
        );
        t += step;
    }
    painter.text(
        Pos2::new(left + 4.0, axis_y + 3.0),
        egui::Align2::LEFT_TOP,
        "s",
        egui::FontId::proportional(10.0),
        weak,
    );
}

/// One mark per label, each dragged to move its label (snapped by `snap`; the current time
/// follows it).
fn marks_ui(
    ui: &mut egui::Ui,
    painter: &egui::Painter,
    rows: &[(Foot, Rect); 2],
    axis: &Axis,
    book: &mut LabelBook,
    snap: &dyn Fn(f64) -> f64,
    id: egui::Id,
) -> TrackOutput {
    let mut out = TrackOutput::default();
    for i in 0..book.labels().len() {
        let label = book.labels()[i];
        let row = rows[usize::from(label.side == Foot::Right)].1;
        let x = axis.x(label.time_s);
        let hit = Rect::from_x_y_ranges(x - MARK_HALF_WIDTH..=x + MARK_HALF_WIDTH, row.y_range());
        let response = ui.interact(hit, id.with(i), Sense::drag());
        response
            .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, label.describe()));
        if response.drag_started() {
            book.begin_move();
        }
        if response.dragged() {
            if let Some(p) = ui.ctx().pointer_interact_pos() {
                let t = snap(axis.t(p.x));
                book.move_to(i, t);
                out.seek_s = Some(t);
            }
        }
        if response.drag_stopped() && book.end_move() {
            out.moved = book.labels().get(i).copied();
        }
        let active = response.hovered() || response.dragged();
        let label = book.labels()[i];
        if active {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        response.on_hover_text(format!("{}: drag to move", label.describe()));
        draw_mark(
            painter,
            row,
            axis.x(label.time_s),
            label.event,
            label.side,
            active,
        );
    }
    out
}

/// Many labels: one hairline per pixel column that holds any, per foot row.
fn density_marks(
    painter: &egui::Painter,
    rows: &[(Foot, Rect); 2],
    axis: &Axis,
    labels: &[crate::session::Label],
) {
    let columns = (axis.x1 - axis.x0).max(1.0) as usize + 1;
    for (side, row) in rows {
        let mut used = vec![false; columns];
        for l in labels.iter().filter(|l| l.side == *side) {
            let x = axis.x(l.time_s);
            if x.is_finite() && x >= axis.x0 && x <= axis.x1 {
                used[((x - axis.x0) as usize).min(columns - 1)] = true;
            }
        }
        let stroke = Stroke::new(1.0, foot_colour(*side));
        for (c, _) in used.iter().enumerate().filter(|(_, u)| **u) {
            let x = axis.x0 + c as f32;
            painter.line_segment(
                [
                    Pos2::new(x, row.top() + 3.0),
                    Pos2::new(x, row.bottom() - 3.0),
                ],
                stroke,
            );
        }
    }
}

/// The file's own events: a diamond each (foot colour, grey for a general event), with its
/// label on hover; a click goes to it.
fn file_events_row_ui(
    ui: &egui::Ui,
    painter: &egui::Painter,
    row: Rect,
    axis: &Axis,
    events: &[crate::trial::Event],
    id: egui::Id,
) {
    let weak = ui.visuals().weak_text_color();
    painter.text(
        Pos2::new(row.left() + 4.0, row.center().y),
        egui::Align2::LEFT_CENTER,
        "file events",
        egui::FontId::proportional(10.0),
        weak,
    );
    let interactive = events.len() <= MAX_MARKS;
    for (i, e) in events.iter().enumerate() {
        if !(axis.t0..=axis.t1).contains(&e.time_s) {
            continue;
        }
        let x = axis.x(e.time_s);
        let colour = match crate::session::classify_event(&e.label, e.context) {
            Some((_, foot)) => foot_colour(foot),
            None => Color32::from_gray(170),
        };
        let c = Pos2::new(x, row.center().y);
        let r = 4.0;
        painter.add(Shape::convex_polygon(
            vec![
                c + Vec2::new(0.0, -r),
                c + Vec2::new(r, 0.0),
                c + Vec2::new(0.0, r),
                c + Vec2::new(-r, 0.0),
            ],
            Color32::TRANSPARENT,
            Stroke::new(1.2, colour),
        ));
        if interactive {
            let what = format!(
                "file event {} ({:?}) at {:.3} s",
                e.label, e.context, e.time_s
            );
            let hit = Rect::from_center_size(c, Vec2::splat(2.0 * r + 2.0));
            let resp = ui.interact(hit, id.with(i), Sense::hover());
            resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, &what));
            resp.on_hover_text(what);
        }
    }
}

/// The plates' contacts: a bar from contact to lift-off, with the plate's name at its start.
fn contacts_row(
    painter: &egui::Painter,
    row: Rect,
    axis: &Axis,
    contacts: &[super::facts::PlateContact],
    weak: Color32,
) {
    painter.text(
        Pos2::new(row.left() + 4.0, row.center().y),
        egui::Align2::LEFT_CENTER,
        "plates",
        egui::FontId::proportional(10.0),
        weak,
    );
    for c in contacts {
        let colour = match c.side {
            Some(f) => foot_colour(f),
            None => plate_colour(c.series),
        };
        let (a, b) = (
            axis.x(c.on_s.max(axis.t0)),
            axis.x(c.off_s.unwrap_or(axis.t1).min(axis.t1)),
        );
        let y = row.center().y;
        painter.line_segment([Pos2::new(a, y), Pos2::new(b, y)], Stroke::new(3.0, colour));
        painter.text(
            Pos2::new(a, y - 1.0),
            egui::Align2::LEFT_BOTTOM,
            &c.plate,
            egui::FontId::proportional(9.0),
            colour,
        );
    }
}

/// The bouts: what the body does, when (a bar per bout, its kind written in it where it fits,
/// and on hover).
fn bouts_row(
    ui: &egui::Ui,
    painter: &egui::Painter,
    row: Rect,
    axis: &Axis,
    bouts: &[crate::dynamics::bouts::Bout],
    id: egui::Id,
) {
    use crate::dynamics::bouts::BoutKind;
    let weak = ui.visuals().weak_text_color();
    painter.text(
        Pos2::new(row.left() + 4.0, row.center().y),
        egui::Align2::LEFT_CENTER,
        "bouts",
        egui::FontId::proportional(10.0),
        weak,
    );
    for (i, b) in bouts.iter().enumerate() {
        if b.end_s < axis.t0 || b.start_s > axis.t1 {
            continue;
        }
        let colour = match b.kind {
            BoutKind::Standing => Color32::from_gray(150),
            BoutKind::Walking => Color32::from_rgb(90, 170, 110),
            BoutKind::Running => Color32::from_rgb(200, 150, 60),
            BoutKind::Turning => Color32::from_rgb(170, 120, 200),
            BoutKind::Unobserved => Color32::from_gray(70),
        };
        let (a, z) = (axis.x(b.start_s.max(axis.t0)), axis.x(b.end_s.min(axis.t1)));
        let bar =
            Rect::from_x_y_ranges(a..=z.max(a + 1.0), row.y_range()).shrink2(Vec2::new(0.5, 3.0));
        painter.rect_filled(bar, 2.0, colour.gamma_multiply(0.45));
        let name = b.kind.name();
        if bar.width() > 8.0 * name.len() as f32 {
            painter.text(
                bar.center(),
                egui::Align2::CENTER_CENTER,
                name,
                egui::FontId::proportional(9.0),
                ui.visuals().text_color(),
            );
        }
        let what = format!("{name} {:.2}–{:.2} s", b.start_s, b.end_s);
        let resp = ui.interact(bar, id.with(i), Sense::hover());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, &what));
        resp.on_hover_text(what);
    }
}

fn draw_mark(
    painter: &egui::Painter,
    row: Rect,
    x: f32,
    event: GaitEvent,
    side: Foot,
    active: bool,
) {
    let colour = foot_colour(side);
    let (w, h) = if active { (7.0, 9.0) } else { (5.5, 7.5) };
    let stroke = Stroke::new(if active { 2.5 } else { 1.5 }, colour);
    let top = row.top() + 2.0;
    let bottom = row.bottom() - 2.0;
    match event {
        GaitEvent::HeelStrike => {
            painter.line_segment([Pos2::new(x, top), Pos2::new(x, bottom)], stroke);
            painter.add(Shape::convex_polygon(
                vec![
                    Pos2::new(x - w, top),
                    Pos2::new(x + w, top),
                    Pos2::new(x, top + h),
                ],
                colour,
                Stroke::NONE,
            ));
        }
        GaitEvent::ToeOff => {
            painter.add(Shape::dashed_line(
                &[Pos2::new(x, top), Pos2::new(x, bottom)],
                stroke,
                3.0,
                2.0,
            ));
            painter.add(Shape::convex_polygon(
                vec![
                    Pos2::new(x - w, bottom),
                    Pos2::new(x + w, bottom),
                    Pos2::new(x, bottom - h),
                ],
                Color32::TRANSPARENT,
                stroke,
            ));
        }
    }
}

/// One method's row on the detector track.
pub struct DetectorRow<'a> {
    pub method: &'a str,
    pub events: &'a crate::events::Events,
}

/// The detector track under the label track: one row per method, the left foot's events in the
/// upper half and the right foot's in the lower half, in the feet's colours (a heel strike: a
/// filled triangle pointing down, a toe off: a hollow one pointing up). Clicking a mark goes to
/// its time; clicking elsewhere scrubs. The reference's events run as faint lines across all
/// rows (in the feet's colours), so that each method's offset shows. Returns the time to go to.
pub fn detector_track_ui(
    ui: &mut egui::Ui,
    rows: &[DetectorRow<'_>],
    reference: Option<&crate::events::Events>,
    (t0, t1): (f64, f64),
    now_s: f64,
) -> Option<f64> {
    if rows.is_empty() {
        return None;
    }
    let (rect, background, axis) =
        track_area(ui, rows.len() as f32 * DETECTOR_ROW_HEIGHT, (t0, t1));
    let visuals = ui.visuals().clone();
    let painter = ui.painter_at(rect);
    let mut seek = None;
    let id = ui.make_persistent_id("detector_track");
    for (k, row) in rows.iter().enumerate() {
        let top = rect.top() + k as f32 * DETECTOR_ROW_HEIGHT;
        let r = Rect::from_x_y_ranges(axis.x0..=axis.x1, top..=top + DETECTOR_ROW_HEIGHT)
            .shrink2(Vec2::new(0.0, 0.5));
        // A hairline under the row, not a fill: on a software renderer the fills under the
        // marks cost about 8 ms of the detector panel's frame.
        painter.line_segment(
            [r.left_bottom(), r.right_bottom()],
            visuals.widgets.noninteractive.bg_stroke,
        );
        painter.text(
            Pos2::new(rect.left() + 4.0, r.center().y),
            egui::Align2::LEFT_CENTER,
            row.method,
            egui::FontId::monospace(10.5),
            visuals.text_color(),
        );
        for (half, side, foot) in [
            (0.0, Foot::Left, &row.events.left),
            (1.0, Foot::Right, &row.events.right),
        ] {
            let y0 = r.top() + half * r.height() / 2.0;
            let band = Rect::from_x_y_ranges(r.x_range(), y0..=y0 + r.height() / 2.0);
            let colour = foot_colour(side);
            for (event, times) in [
                (GaitEvent::HeelStrike, &foot.heel_strike),
                (GaitEvent::ToeOff, &foot.toe_off),
            ] {
                for (i, &t) in times.iter().enumerate() {
                    if !(t0..=t1).contains(&t) {
                        continue;
                    }
                    let x = axis.x(t);
                    let hit = Rect::from_x_y_ranges(x - 4.0..=x + 4.0, band.y_range());
                    let what = format!(
                        "{} {} {} at {t:.3} s",
                        row.method,
                        side.name(),
                        event.name()
                    );
                    let response = ui.interact(
                        hit,
                        id.with((k, side == Foot::Right, event == GaitEvent::ToeOff, i)),
                        Sense::click(),
                    );
                    response
                        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &what));
                    let hovered = response.hovered();
                    if response.on_hover_text(&what).clicked() {
                        seek = Some(t);
                    }
                    let w = if hovered { 5.0 } else { 3.5 };
                    let (a, b) = (band.top() + 1.0, band.bottom() - 1.0);
                    let shape = match event {
                        GaitEvent::HeelStrike => Shape::convex_polygon(
                            vec![Pos2::new(x - w, a), Pos2::new(x + w, a), Pos2::new(x, b)],
                            colour,
                            Stroke::NONE,
                        ),
                        GaitEvent::ToeOff => Shape::convex_polygon(
                            vec![Pos2::new(x - w, b), Pos2::new(x + w, b), Pos2::new(x, a)],
                            Color32::TRANSPARENT,
                            Stroke::new(1.2, colour),
                        ),
                    };
                    painter.add(shape);
                }
            }
        }
    }
    if let Some(r) = reference {
        for (side, foot) in [(Foot::Left, &r.left), (Foot::Right, &r.right)] {
            let stroke = Stroke::new(1.0, foot_colour(side).gamma_multiply(0.45));
            for &t in foot.heel_strike.iter().chain(&foot.toe_off) {
                if (t0..=t1).contains(&t) {
                    let x = axis.x(t);
                    painter.line_segment(
                        [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
                        stroke,
                    );
                }
            }
        }
    }
    let scrub = cursor_and_scrub(
        &painter,
        axis,
        rect,
        &background,
        now_s,
        ("detector track", visuals.text_color()),
    );
    seek.or(scrub)
}

/// A track's area, `height` tall across the panel, its background's response and its time axis
/// (right of the row names, aligned with the other tracks').
fn track_area(
    ui: &mut egui::Ui,
    height: f32,
    (t0, t1): (f64, f64),
) -> (Rect, egui::Response, Axis) {
    let width = ui.available_width().max(200.0);
    let (rect, background) =
        ui.allocate_exact_size(Vec2::new(width, height), Sense::click_and_drag());
    let axis = Axis {
        t0,
        t1: t1.max(t0 + 1e-6),
        x0: rect.left() + GUTTER,
        x1: rect.right() - 8.0,
    };
    (rect, background, axis)
}

/// The current time's line across a track, and where a click or drag on its background goes
/// (a mark's own click wins over it).
fn cursor_and_scrub(
    painter: &egui::Painter,
    axis: Axis,
    rect: Rect,
    background: &egui::Response,
    now_s: f64,
    (name, colour): (&str, Color32),
) -> Option<f64> {
    let x_now = axis.x(now_s);
    painter.line_segment(
        [
            Pos2::new(x_now, rect.top()),
            Pos2::new(x_now, rect.bottom()),
        ],
        Stroke::new(1.5, colour),
    );
    background.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, name));
    if background.clicked() || background.dragged() {
        background.interact_pointer_pos().map(|p| axis.t(p.x))
    } else {
        None
    }
}

/// Height of one check's row on the physics track.
const PHYSICS_ROW_HEIGHT: f32 = 12.0;

/// One check's row on the physics track: the frames it judged, those near its bound and those
/// where it fails, as `[first, last]` frame runs of `time_s`.
pub struct PhysicsRow<'a> {
    pub name: &'a str,
    pub what: &'a str,
    pub checked: &'a [[usize; 2]],
    pub borderline: &'a [[usize; 2]],
    pub failing: &'a [[usize; 2]],
}

pub const PASS: Color32 = Color32::from_rgb(60, 150, 80);
pub const BORDERLINE: Color32 = Color32::from_rgb(215, 150, 40);
pub const FAIL: Color32 = Color32::from_rgb(205, 55, 50);

/// The physics track under the label track: one row per law of physics, green where it was
/// judged and holds, amber near its bound, red where it fails. Clicking a red stretch goes to
/// its start; clicking elsewhere scrubs. Returns the time to go to.
pub fn physics_track_ui(
    ui: &mut egui::Ui,
    rows: &[PhysicsRow<'_>],
    time_s: &[f64],
    (t0, t1): (f64, f64),
    now_s: f64,
    folded: bool,
) -> PhysicsOutput {
    let mut out = PhysicsOutput::default();
    if rows.is_empty() || time_s.is_empty() {
        return out;
    }
    // Open, a heading row above the laws' rows folds them; folded, the one row's name opens them.
    let heading = if folded { 0.0 } else { PHYSICS_ROW_HEIGHT };
    let (rect, background, axis) = track_area(
        ui,
        heading + rows.len() as f32 * PHYSICS_ROW_HEIGHT,
        (t0, t1),
    );
    let visuals = ui.visuals().clone();
    let painter = ui.painter_at(rect);
    let time = |i: usize| time_s[i.min(time_s.len() - 1)];
    let mut seek = None;
    let id = ui.make_persistent_id("physics_track");
    let toggle_rect = Rect::from_min_size(rect.min, Vec2::new(GUTTER - 4.0, PHYSICS_ROW_HEIGHT));
    let (toggle_text, toggle_hover) = if folded {
        (
            "+ physics",
            "every law in one row (a frame as bad as its worst law): click to open a row per law",
        )
    } else {
        (
            "- physics",
            "one row per law of physics: click to fold them into one row",
        )
    };
    let toggle = ui.interact(toggle_rect, id.with("fold"), Sense::click());
    toggle.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, toggle_text));
    out.toggle = toggle.on_hover_text(toggle_hover).clicked();
    if !folded {
        painter.text(
            Pos2::new(rect.left() + 4.0, toggle_rect.center().y),
            egui::Align2::LEFT_CENTER,
            toggle_text,
            egui::FontId::proportional(10.0),
            visuals.strong_text_color(),
        );
    }
    for (k, row) in rows.iter().enumerate() {
        let top = rect.top() + heading + k as f32 * PHYSICS_ROW_HEIGHT;
        let r = Rect::from_x_y_ranges(
            axis.x0..=axis.x1,
            top + 1.5..=top + PHYSICS_ROW_HEIGHT - 1.5,
        );
        let (name, font) = if folded {
            (toggle_text, egui::FontId::proportional(10.0))
        } else {
            (row.name, egui::FontId::monospace(9.5))
        };
        painter.text(
            Pos2::new(rect.left() + 4.0, r.center().y),
            egui::Align2::LEFT_CENTER,
            name,
            font,
            visuals.text_color(),
        );
        let span = |run: &[usize; 2]| {
            let (a, b) = (axis.x(time(run[0])), axis.x(time(run[1])));
            Rect::from_x_y_ranges(a.max(axis.x0)..=(b.max(a + 1.5)).min(axis.x1), r.y_range())
        };
        for (runs, colour) in [
            (row.checked, PASS.gamma_multiply(0.55)),
            (row.borderline, BORDERLINE),
            (row.failing, FAIL),
        ] {
            for run in runs {
                if time(run[1]) < t0 || time(run[0]) > t1 {
                    continue;
                }
                painter.rect_filled(span(run), 0.0, colour);
            }
        }
        for (i, run) in row.failing.iter().enumerate() {
            let hit = span(run).expand2(Vec2::new(2.0, 0.0));
            let text = format!(
                "{}: fails at {:.2}–{:.2} s (click to go there)",
                row.what,
                time(run[0]),
                time(run[1])
            );
            let response = ui.interact(hit, id.with((k, i)), Sense::click());
            response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &text));
            if response.on_hover_text(&text).clicked() {
                seek = Some(time(run[0]));
            }
        }
    }
    let scrub = cursor_and_scrub(
        &painter,
        axis,
        rect,
        &background,
        now_s,
        ("physics track", visuals.text_color()),
    );
    out.seek_s = seek.or(scrub);
    out
}

/// What the physics track asks for: a time to go to, and whether its rows fold or open.
#[derive(Default)]
pub struct PhysicsOutput {
    pub seek_s: Option<f64>,
    pub toggle: bool,
}

/// The physics rows folded into one: at each frame the worst of the laws (failing over near
/// its bound over judged), as frame runs; its hover names the laws that fail.
pub struct FoldedRows {
    what: String,
    checked: Vec<[usize; 2]>,
    borderline: Vec<[usize; 2]>,
    failing: Vec<[usize; 2]>,
}

impl FoldedRows {
    pub fn new(rows: &[PhysicsRow<'_>]) -> FoldedRows {
        fn union<'r>(
            rows: &'r [PhysicsRow<'r>],
            pick: fn(&PhysicsRow<'r>) -> &'r [[usize; 2]],
        ) -> Vec<[usize; 2]> {
            union_of_runs(rows.iter().flat_map(|r| pick(r).iter().copied()))
        }
        let failing_names: Vec<&str> = rows
            .iter()
            .filter(|r| !r.failing.is_empty())
            .map(|r| r.name)
            .collect();
        let what = match failing_names.len() {
            0 => format!("{} laws of physics", rows.len()),
            _ => format!(
                "{} laws of physics ({} failing: {})",
                rows.len(),
                failing_names.len(),
                failing_names.join(", ")
            ),
        };
        FoldedRows {
            what,
            checked: union(rows, |r| r.checked),
            borderline: union(rows, |r| r.borderline),
            failing: union(rows, |r| r.failing),
        }
    }

    pub fn row(&self) -> PhysicsRow<'_> {
        PhysicsRow {
            name: "physics",
            what: &self.what,
            checked: &self.checked,
            borderline: &self.borderline,
            failing: &self.failing,
        }
    }
}

/// Inclusive frame runs merged where they overlap or touch, in order.
pub fn union_of_runs(runs: impl Iterator<Item = [usize; 2]>) -> Vec<[usize; 2]> {
    let mut all: Vec<[usize; 2]> = runs.filter(|r| r[0] <= r[1]).collect();
    all.sort_unstable();
    let mut out: Vec<[usize; 2]> = Vec::with_capacity(all.len());
    for r in all {
        match out.last_mut() {
            Some(last) if r[0] <= last[1].saturating_add(1) => last[1] = last[1].max(r[1]),
            _ => out.push(r),
        }
    }
    out
}

#[cfg(test)]
mod fold_tests {
    use super::{union_of_runs, FoldedRows, PhysicsRow};

    #[test]
    fn runs_merge_where_they_overlap_or_touch() {
        let runs = [[10, 20], [0, 4], [5, 6], [18, 30], [40, 40], [3, 2]];
        assert_eq!(
            union_of_runs(runs.into_iter()),
            vec![[0, 6], [10, 30], [40, 40]]
        );
        assert!(union_of_runs(std::iter::empty()).is_empty());
    }

    #[test]
    fn the_folded_row_is_the_worst_of_the_laws_and_names_those_that_fail() {
        let rows = [
            PhysicsRow {
                name: "skate",
                what: "a planted foot does not slide",
                checked: &[[0, 50]],
                borderline: &[[10, 12]],
                failing: &[[30, 35]],
            },
            PhysicsRow {
                name: "friction",
                what: "friction",
                checked: &[[40, 90]],
                borderline: &[[60, 70]],
                failing: &[],
            },
        ];
        let folded = FoldedRows::new(&rows);
        let row = folded.row();
        assert_eq!(row.checked, &[[0, 90]]);
        assert_eq!(row.borderline, &[[10, 12], [60, 70]]);
        assert_eq!(row.failing, &[[30, 35]]);
        assert_eq!(row.what, "2 laws of physics (1 failing: skate)");
    }
}
