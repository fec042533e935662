//! Plots to files (SVG and PNG) with `plotters`: line charts of several series, and the axis
//! ticks that both these files and the window's plots use ([`Ticks`]). Text uses the embedded
//! Hack font (MIT; assets/fonts/Hack-Regular.txt), so no system font is needed.
//!
//! # Ticks
//! An axis over `lo..=hi` gets ticks at the multiples of a 1-2-5 step (…, 0.2, 0.5, 1, 2, 5, …)
//! that lie inside the range (the last tick is never beyond the data's end), each written with
//! the decimals of the step ([`tick_label`]: 0.5 s ticks read `0.5 1.0 1.5`, 200 N ticks `200
//! 400`), never `-0`, and `–` for a value that is not a number. Values that need more than six
//! digits before or after the point are written in scientific notation.
//!
//! # Output
//! A chart is rendered to bytes, never to a file: the SVG to a string, the PNG to an RGB buffer
//! in memory encoded by `png`. The caller writes them (`report`, `ui`), through
//! [`crate::io::write_atomic`].

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use thiserror::Error;

/// Why a chart could not be drawn or written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// plotters' own error, as it says it.
    #[error("{0}")]
    Draw(String),
    /// The PNG encoder's error.
    #[error("cannot encode the PNG: {0}")]
    Encode(#[from] png::EncodingError),
}

type Result<T> = std::result::Result<T, PlotError>;

static FONT: &[u8] = include_bytes!("../assets/fonts/Hack-Regular.ttf");

fn register() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The smallest 1-2-5 step (…, 0.2, 0.5, 1, 2, 5, 10, …) at least `min_step`; `None` for a
/// step that is not a positive finite number.
pub fn nice_step(min_step: f64) -> Option<f64> {
    if !(min_step.is_finite() && min_step > 0.0) {
        return None;
    }
    let decade = 10f64.powf(min_step.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        // A tolerance so that 0.2 (stored as 0.2000…01) is its own step.
        .find(|s| *s >= min_step * (1.0 - 1e-9))
        .or(Some(10.0 * decade))
}

/// The ticks of one axis: a step and the multiples of it inside a range.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    pub step: f64,
    pub values: Vec<f64>,
}

/// At most 10,000 ticks: more is a degenerate range, not an axis.
const MAX_TICKS: i64 = 10_000;

impl Ticks {
    /// Ticks at the multiples of `step` inside `lo..=hi` (a tick within a millionth of a step of
    /// an end counts as inside). Empty for a step or a range that is not finite, or a range
    /// holding more than 10,000 ticks.
    pub fn with_step(lo: f64, hi: f64, step: f64) -> Ticks {
        let mut values = Vec::new();
        if lo.is_finite() && hi.is_finite() && step.is_finite() && step > 0.0 && hi >= lo {
            let first = (lo / step - 1e-6).ceil() as i64;
            let last = (hi / step + 1e-6).floor() as i64;
            if last >= first && last - first <= MAX_TICKS {
                values = (first..=last)
                    .map(|i| {
                        let v = i as f64 * step;
                        // 3 × 0.1 is 0.30000000000000004: put it on the step's decimals.
                        let d = tick_decimals(step) as i32;
                        let k = 10f64.powi(d);
                        if d <= 12 {
                            (v * k).round() / k
                        } else {
                            v
                        }
                    })
                    .collect();
            }
        }
        Ticks { step, values }
    }

    /// About `target` ticks (at least 2 where the range allows) over `lo..=hi`, at a 1-2-5 step.
    pub fn about(lo: f64, hi: f64, target: usize) -> Ticks {
        let span = hi - lo;
        let step = nice_step(span / target.max(1) as f64).unwrap_or(1.0);
        let t = Ticks::with_step(lo, hi, step);
        if t.values.len() < 2 && span > 0.0 {
            // A range just under two steps: the next smaller 1-2-5 step.
            if let Some(smaller) = nice_step(step / 2.5) {
                return Ticks::with_step(lo, hi, smaller);
            }
        }
        t
    }

    /// The tick labels, each with the step's decimals.
    pub fn labels(&self) -> Vec<String> {
        self.values
            .iter()
            .map(|v| tick_label(*v, self.step))
            .collect()
    }
}

/// How many decimals a tick step needs: 0 for 1, 2, 5, 10 …; 1 for 0.5 and 0.2; 2 for 0.25 and
/// 0.05. At most 12.
pub fn tick_decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (0..=12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(12)
}

/// A tick's label: `value` written with the decimals of `step` (never `-0`); scientific notation
/// for values of seven or more digits or steps under 1e-6; `–` for a value that is not a number.
pub fn tick_label(value: f64, step: f64) -> String {
    if !value.is_finite() {
        return "–".to_string();
    }
    let magnitude = value.abs().max(step.abs());
    if magnitude >= 1e7 || (step.is_finite() && step > 0.0 && step < 1e-6) {
        // Scientific, with the step's significant digits.
        let digits = if step.is_finite() && step > 0.0 && value != 0.0 {
            ((value.abs().log10().floor() - step.log10().floor()).max(0.0) as usize).min(12)
        } else {
            0
        };
        return format!("{value:.digits$e}");
    }
    let d = tick_decimals(step);
    let text = format!("{value:.d$}");
    // "-0", "-0.0": a value that rounds to zero is zero.
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        text[1..].to_string()
    } else {
        text
    }
}

/// One series of [`line_chart`], drawn in the next colour of the palette.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// One curve of a [`Chart`], with its own colour and line style.
#[derive(Clone, Debug)]
pub struct Curve {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub rgb: [u8; 3],
    pub dashed: bool,
    /// Line width, px.
    pub width: u32,
}

/// A vertical line of a [`Chart`] (an event).
#[derive(Clone, Debug)]
pub struct Mark {
    pub x: f64,
    pub rgb: [u8; 3],
    pub dashed: bool,
}

/// A chart to write: curves, vertical marks, axis names.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    pub marks: Vec<Mark>,
    /// A dot at every point of every curve.
    pub markers: bool,
}

const COLOURS: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Size of the written charts, px.
const SIZE: (u32, u32) = (1000, 600);

/// The finite data range of the chart's curves: (x0, x1, y0, y1); the unit square when there is
/// nothing to plot.
fn data_range(chart: &Chart) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in chart.curves.iter().flat_map(|c| c.points.iter()) {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    if x1 - x0 < 1e-9 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    if y1 - y0 < 1e-9 {
        let pad = (y0.abs() * 0.1).max(1.0);
        (y0, y1) = (y0 - pad, y1 + pad);
    }
    (x0, x1, y0, y1)
}

/// The step between consecutive key points (1 when there are fewer than two).
fn key_step(keys: &[f64]) -> f64 {
    let step = keys
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if step.is_finite() {
        step
    } else {
        1.0
    }
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Draws `charts` top to bottom in `root`, one under the other, sharing one x range (the widest
/// of their data's) when there are several.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    charts: &[Chart],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw(format!("{e:?}"));
    root.fill(&WHITE).map_err(e)?;
    let shared = (charts.len() > 1).then(|| {
        charts
            .iter()
            .map(data_range)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, d| {
                (r.0.min(d.0), r.1.max(d.1))
            })
    });
    for (area, chart) in root
        .split_evenly((charts.len().max(1), 1))
        .into_iter()
        .zip(charts)
    {
        draw_one(&area, chart, shared)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// One chart in `root`; `x`: the x range to show instead of the data's own.
fn draw_one<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
    x: Option<(f64, f64)>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw(format!("{e:?}"));
    let (x0, x1, y0, y1) = data_range(chart);
    let (x0, x1) = x.unwrap_or((x0, x1));
    let pad = (y1 - y0) * 0.05;
    let (y0, y1) = (y0 - pad, y1 + pad);
    // plotters places the ticks (1-2-5 steps inside the range); their labels take the
    // decimals of the step between them.
    let (nx, ny) = (8usize, 6usize);
    let x_step = key_step(&RangedCoordf64::from(x0..x1).key_points(nx));
    let y_step = key_step(&RangedCoordf64::from(y0..y1).key_points(ny));
    let mut c = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        // Room for the last x label, centred on the right end of the axis.
        .margin_right(36)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_labels(nx)
        .y_labels(ny)
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick_label(*v, x_step))
        .y_label_formatter(&|v| tick_label(*v, y_step))
        .draw()
        .map_err(e)?;
    for m in &chart.marks {
        if !(m.x.is_finite() && (x0..=x1).contains(&m.x)) {
            continue;
        }
        let style = rgb(m.rgb).mix(0.8).stroke_width(1);
        let pts = vec![(m.x, y0), (m.x, y1)];
        if m.dashed {
            c.draw_series(DashedLineSeries::new(pts, 6, 4, style))
                .map_err(e)?;
        } else {
            c.draw_series(LineSeries::new(pts, style)).map_err(e)?;
        }
    }
    for curve in &chart.curves {
        let colour = rgb(curve.rgb);
        let style = colour.stroke_width(curve.width.max(1));
        // Each run of finite points is its own line: a gap in the data is a gap in the curve.
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &p in &curve.points {
            if p.0.is_finite() && p.1.is_finite() {
                if let Some(r) = runs.last_mut() {
                    r.push(p);
                }
            } else if runs.last().is_some_and(|r| !r.is_empty()) {
                runs.push(Vec::new());
            }
        }
        let mut first = true;
        for run in runs.into_iter().filter(|r| !r.is_empty()) {
            let drawn = if curve.dashed {
                c.draw_series(DashedLineSeries::new(run.clone(), 8, 5, style))
                    .map_err(e)?
            } else {
                c.draw_series(LineSeries::new(run.clone(), style))
                    .map_err(e)?
            };
            if first {
                let w = curve.width.max(1);
                drawn.label(curve.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(w))
                });
                first = false;
            }
            if chart.markers {
                c.draw_series(run.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                    .map_err(e)?;
            }
        }
    }
    if chart.curves.iter().any(|c| !c.name.is_empty()) {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The size of a stack of `n` charts: one chart's, or 360 px a chart when several.
fn stack_size(n: usize) -> (u32, u32) {
    if n <= 1 {
        SIZE
    } else {
        (SIZE.0, 360 * n as u32)
    }
}

/// The chart as SVG text.
pub fn chart_svg(chart: &Chart) -> Result<String> {
    stack_svg(std::slice::from_ref(chart))
}

/// Charts one under the other (one x range: the window's stacked plots) as SVG text.
pub fn stack_svg(charts: &[Chart]) -> Result<String> {
    register();
    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, stack_size(charts.len())).into_drawing_area(),
        charts,
    )?;
    Ok(svg)
}

/// The chart as PNG bytes (8-bit RGB), rendered in memory.
pub fn chart_png(chart: &Chart) -> Result<Vec<u8>> {
    stack_png(std::slice::from_ref(chart))
}

/// Charts one under the other (one x range) as PNG bytes (8-bit RGB), rendered in memory.
pub fn stack_png(charts: &[Chart]) -> Result<Vec<u8>> {
    register();
    let (w, h) = stack_size(charts.len());
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    draw(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        charts,
    )?;
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&rgb)?;
    writer.finish()?;
    Ok(out)
}

/// A line chart of the series in the palette's colours, with a dot at every point if
/// `markers`.
pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    markers: bool,
) -> Chart {
    Chart {
        title: title.to_string(),
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        curves: series
            .iter()
            .enumerate()
            .map(|(k, s)| Curve {
                name: s.name.clone(),
                points: s.points.clone(),
                rgb: COLOURS[k % COLOURS.len()],
                dashed: false,
                width: 2,
            })
            .collect(),
        marks: Vec::new(),
        markers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Over many ranges and targets: the ticks are multiples of a 1-2-5 step, inside the range
    /// (the last one never after its end), at least two where the range spans a step, and their
    /// labels read back the tick values to the step's precision, all distinct, never "-0".
    #[test]
    fn ticks_over_many_ranges() {
        let mut checked = 0;
        for lo_k in -40..=40 {
            for span_exp in -4..=5 {
                for span_m in [1.0, 1.3, 2.2, 3.7, 5.55, 7.9] {
                    let lo = lo_k as f64 * 0.137 * 10f64.powi(span_exp);
                    let span = span_m * 10f64.powi(span_exp);
                    let hi = lo + span;
                    for target in [3, 5, 8, 12] {
                        let t = Ticks::about(lo, hi, target);
                        let m = t.step / 10f64.powf(t.step.log10().floor());
                        assert!(
                            [1.0, 2.0, 5.0].iter().any(|x| (m - x).abs() < 1e-9),
                            "step {} for {lo}..{hi}",
                            t.step
                        );
                        assert!(t.values.len() >= 2, "{lo}..{hi} target {target}: {t:?}");
                        assert!(t.values.len() <= 2 * target + 3, "{lo}..{hi}: {t:?}");
                        let eps = t.step * 1e-6;
                        for v in &t.values {
                            assert!(*v >= lo - eps && *v <= hi + eps, "{v} outside {lo}..{hi}");
                        }
                        let labels = t.labels();
                        for (v, s) in t.values.iter().zip(&labels) {
                            let back: f64 = s.parse().unwrap_or_else(|_| panic!("{s}"));
                            assert!((back - v).abs() <= t.step * 1e-3, "{s} for {v}");
                            assert!(!s.starts_with("-0") || back != 0.0, "{s}");
                            assert_ne!(s, "-0");
                        }
                        let mut uniq = labels.clone();
                        uniq.dedup();
                        assert_eq!(uniq.len(), labels.len(), "{labels:?}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000);
    }

    /// What the issue saw: half seconds say 0.5, not 0 0 1 2 2 2; a trial ending at 5.55 s has
    /// no tick at 6; 4500 N is `4500`, not `4500. 0`; no `-0`.
    #[test]
    fn tick_labels_are_formatted_to_the_step() {
        let t = Ticks::with_step(0.0, 5.0, 0.5);
        assert_eq!(
            t.labels(),
            ["0.0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0", "3.5", "4.0", "4.5", "5.0"]
        );
        let t = Ticks::with_step(0.0, 5.55, 1.0);
        assert_eq!(t.values.last(), Some(&5.0));
        assert_eq!(tick_label(4500.0, 500.0), "4500");
        assert_eq!(tick_label(-0.0001, 0.1), "0.0");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(0.25, 0.25), "0.25");
        assert_eq!(tick_label(1.0, 0.05), "1.00");
        assert_eq!(tick_label(f64::NAN, 1.0), "–");
        assert_eq!(tick_label(2.0e7, 1.0e7), "2e7");
        assert_eq!(tick_decimals(0.2), 1);
        assert_eq!(tick_decimals(20.0), 0);
        assert_eq!(nice_step(0.3), Some(0.5));
        assert_eq!(nice_step(0.2), Some(0.2));
        assert_eq!(nice_step(0.0), None);
        assert_eq!(nice_step(f64::NAN), None);
        // Degenerate ranges give no ticks rather than a panic or millions of them.
        assert!(Ticks::with_step(0.0, 1e12, 1e-6).values.is_empty());
        assert!(Ticks::with_step(f64::NAN, 1.0, 0.1).values.is_empty());
        assert!(Ticks::about(3.0, 3.0, 5).values.len() <= 1);
    }

    /// A line chart in memory: a PNG of the chart's size with a drawing on it (not one colour),
    /// the SVG's tick labels those of the formatter, the last x label inside the picture.
    #[test]
    fn line_chart_renders_both_formats_with_formatted_ticks() {
        let series = [Series {
            name: "a".into(),
            points: (0..=100)
                .map(|i| (i as f64 / 100.0, 4500.0 * (i as f64 / 30.0).sin()))
                .collect(),
        }];
        let chart = line_chart("t", "normalised time", "N", &series, false);
        let png_bytes = chart_png(&chart).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(png_bytes))
            .read_info()
            .unwrap();
        assert_eq!((reader.info().width, reader.info().height), SIZE);
        let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut pixels).unwrap();
        let colours: std::collections::HashSet<&[u8]> = pixels.chunks(3).collect();
        assert!(colours.len() > 10, "{} colours", colours.len());
        let svg = chart_svg(&chart).unwrap();
        let texts: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| t.split('>').nth(1))
            .map(|t| t.split('<').next().unwrap_or("").trim())
            .collect();
        for want in ["0.0", "0.2", "1.0", "0", "4000", "-1000"] {
            assert!(texts.contains(&want), "{want} not in {texts:?}");
        }
        assert!(
            !texts.iter().any(|t| t.contains(". ") || *t == "-0"),
            "{texts:?}"
        );
        // The label of x = 1.0 is placed left of the picture's right edge with its width.
        let one = svg
            .split("<text")
            .find(|t| {
                t.split('>')
                    .nth(1)
                    .is_some_and(|s| s.split('<').next().unwrap_or("").trim() == "1.0")
            })
            .unwrap();
        let x: f64 = one
            .split("x=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .and_then(|s| s.parse().ok())
            .unwrap();
        assert!(x + 20.0 < 1000.0, "last x label at {x}");
    }
}
