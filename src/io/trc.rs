//! TRC reader (OpenSim / Motion Analysis marker files).
//!
//! Layout: a `PathFileType` line, a line of header keys and one of values (`DataRate`,
//! `NumFrames`, `NumMarkers`, `Units`, …; separated by one tab or by runs of tabs, padded with
//! spaces, as OpenSim reads them), the marker labels (`Frame#`, `Time`, then one label
//! per three columns), the `X1 Y1 Z1 …` line, then one row per frame. Empty fields are missing
//! samples. TRC carries no axis information: OpenSim's convention (Y up) is assumed.
//!
//! The rows are streamed ([`read_from`]): blocks of whole lines (about 8 MiB) are parsed in
//! parallel (rayon) and appended to the markers, so that reading an hour of capture holds the
//! markers and one block, never the text. The markers a file asks for (labels × rows) are
//! bounded by the bytes that hold them ([`SAMPLES_PER_BYTE`]). Fewer rows than `NumFrames`, or a
//! last row with fewer fields than the row before it (a file cut inside it), are warnings.

use std::io::BufRead;

use glam::DVec3;
use rayon::prelude::*;

use crate::io::lines::{count_lines, next_plain_field, parse_f64, tab_fields, utf8, LineReader};
use crate::io::TextError;
use crate::trial::{Axis, Format, Markers, Trial};

/// Marker samples (labels × rows) allowed per byte of text read, beyond [`SAMPLE_SLACK`]. A
/// sample takes at least a tab in a real row ("\t\t\t" for a missing marker: three bytes for
/// one sample); a row that omits the fields of its markers (`1\t0.01\n` for 100,000 labels)
/// would otherwise make a few bytes ask for megabytes.
pub const SAMPLES_PER_BYTE: u64 = 2;
/// Samples always allowed whatever the size (24 MiB of markers).
pub const SAMPLE_SLACK: u64 = 1 << 20;

/// Bytes of rows parsed at once.
const BLOCK_BYTES: usize = 8 << 20;
/// Below this a block is parsed on the calling thread.
const PARALLEL_BYTES: usize = 256 << 10;

fn length_scale(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(0.001),
        "cm" => Some(0.01),
        "m" => Some(1.0),
        _ => None,
    }
}

/// The header's keys and values, paired. Fields are split at tabs and trimmed of spaces; when
/// the two lines have as many fields, they pair by position (an empty value stays empty);
/// otherwise the fields are separated by runs of tabs (OpenSim's own example files are written
/// so, and OpenSim 4.6 reads them): empty fields are dropped from both lines before pairing.
fn header_fields<'a>(keys: &'a str, values: &'a str) -> (Vec<&'a str>, Vec<&'a str>) {
    let split = |l: &'a str| -> Vec<&'a str> { l.split('\t').map(str::trim).collect() };
    let (k, v) = (split(keys), split(values));
    if k.len() == v.len() {
        return (k, v);
    }
    let dense =
        |f: Vec<&'a str>| -> Vec<&'a str> { f.into_iter().filter(|x| !x.is_empty()).collect() };
    (dense(k), dense(v))
}

fn err(line: usize, why: impl Into<String>) -> TextError {
    TextError {
        line,
        why: why.into(),
    }
}

/// Reads a TRC file from its text.
pub fn read(text: &str) -> Result<Trial, TextError> {
    read_from(text.as_bytes(), Some(text.len() as u64))
}

/// Reads a TRC file from a stream (`size_hint`: the file's length when known, used only to
/// reserve the markers at once).
pub fn read_from(r: impl BufRead + Send, size_hint: Option<u64>) -> Result<Trial, TextError> {
    let mut lines = LineReader::new(r);
    let TrcHeader {
        rate,
        n_markers,
        declared_frames,
        scale,
        labels,
    } = read_header(&mut lines)?;

    let ctx = RowContext {
        n_markers,
        scale,
        labels: &labels,
    };
    let mut positions: Vec<DVec3> = Vec::new();
    // Reserved at once when NumFrames is plausible for the file's size (a sample written takes
    // 20 bytes or more: three numbers); otherwise the markers grow with the rows read.
    if let (Some(d), Some(size)) = (declared_frames, size_hint) {
        let want = (d as u64).saturating_mul(n_markers as u64);
        if want.saturating_mul(8) <= size {
            positions.reserve_exact(want as usize);
        }
    }
    let mut rows = 0usize;
    let mut first_time = None;
    let mut times: Vec<f64> = Vec::new();
    // This block is parsed while the next is read and the rows of the one before are appended
    // to the markers; each piece's rows go into a buffer kept from block to block (fresh ones
    // cost a page fault per 4 KiB).
    let (mut block, mut read_ahead) = (Vec::new(), Vec::new());
    let (mut parsed_now, mut parsed_before): (Vec<Parsed>, Vec<Parsed>) = Default::default();
    let append = |done: &[Parsed], positions: &mut Vec<DVec3>, times: &mut Vec<f64>| {
        for p in done {
            positions.extend_from_slice(&p.positions);
            times.extend_from_slice(&p.times);
        }
    };
    // Fields of the file's last data row and of the row before it: a file cut inside its last
    // row leaves it shorter.
    let (mut before_last_fields, mut last_fields) = (None, None);
    let mut next = lines.next_block(BLOCK_BYTES, &mut block)?;
    while let Some(first_line) = next {
        let (b, l) = last_two_row_fields(&block);
        if l.is_some() {
            before_last_fields = b.or(last_fields);
            last_fields = l;
        }
        // Check what these rows can ask for before parsing them: at most one row per line.
        let pieces = split_lines(&block, first_line);
        let lines_in_block: usize = pieces.iter().map(|p| p.2).sum();
        let most_rows = rows as u64 + lines_in_block as u64 + 1;
        let samples = most_rows.saturating_mul(n_markers as u64);
        let allowed = lines
            .bytes()
            .saturating_mul(SAMPLES_PER_BYTE)
            .saturating_add(SAMPLE_SLACK);
        if samples > allowed {
            return Err(err(
                first_line,
                format!(
                    "NumMarkers {n_markers} × up to {most_rows} rows is {samples} marker samples \
                     ({} MB) from {} bytes of text: more than {SAMPLES_PER_BYTE} per byte \
                     (+{SAMPLE_SLACK}); the rows lack their markers' fields",
                    samples.saturating_mul(24) / 1_000_000,
                    lines.bytes()
                ),
            ));
        }
        parsed_now.resize_with(pieces.len(), Parsed::default);
        let parse =
            |(p, out): (&(&[u8], usize, usize), &mut Parsed)| parse_rows(p.0, p.1, p.2, &ctx, out);
        let mut read_next = || {
            append(&parsed_before, &mut positions, &mut times);
            lines.next_block(BLOCK_BYTES, &mut read_ahead)
        };
        let (parsed, read): (Vec<Result<(), TextError>>, _) = if block.len() < PARALLEL_BYTES {
            (
                pieces.iter().zip(&mut parsed_now).map(parse).collect(),
                read_next(),
            )
        } else {
            rayon::join(
                || pieces.par_iter().zip(&mut parsed_now).map(parse).collect(),
                read_next,
            )
        };
        for (result, p) in parsed.into_iter().zip(&mut parsed_now) {
            result?;
            if first_time.is_none() {
                first_time = p.first_time.take().transpose()?;
            }
            rows += p.rows;
        }
        next = read?;
        drop(pieces);
        block.clear();
        std::mem::swap(&mut block, &mut read_ahead);
        std::mem::swap(&mut parsed_now, &mut parsed_before);
    }
    append(&parsed_before, &mut positions, &mut times);
    if rows == 0 {
        return Err(err(6, "no data rows"));
    }
    positions.shrink_to_fit();
    let mut trial = Trial::empty(Format::Trc);
    trial.warnings = count_warnings(declared_frames, rows, before_last_fields, last_fields);
    let rate = rate_from_times(rate, &times, &mut trial.warnings);
    trial.point_rate_hz = rate;
    // The time column is often rounded: snap the first time to the frame grid.
    trial.first_frame_time_s = (first_time.unwrap_or(0.0) * rate).round() / rate;
    trial.vertical_axis = Axis::Y;
    trial.markers = Markers {
        labels,
        frames: rows,
        positions_m: positions,
    };
    Ok(trial)
}

/// The TRC header's five lines: the rate, the marker count and labels, NumFrames when it is
/// a number, and the metres per unit.
struct TrcHeader {
    rate: f64,
    n_markers: usize,
    declared_frames: Option<usize>,
    scale: f64,
    labels: Vec<String>,
}

/// The header (PathFileType, keys, values, labels, X1 Y1 Z1), checked.
fn read_header<R: BufRead>(lines: &mut LineReader<R>) -> Result<TrcHeader, TextError> {
    let mut header: Vec<String> = Vec::with_capacity(5);
    while header.len() < 5 {
        match lines.next_line()? {
            Some((_, l)) => header.push(l.to_string()),
            None => break,
        }
    }
    if !header
        .first()
        .is_some_and(|l| l.starts_with("PathFileType"))
    {
        return Err(err(
            1,
            "not a TRC file: the first line does not start with PathFileType",
        ));
    }
    if header.len() < 5 {
        return Err(err(
            header.len(),
            format!(
                "the file ends at line {} inside the header (PathFileType, keys, values, labels, X1 Y1 Z1)",
                header.len()
            ),
        ));
    }
    let (keys, values) = header_fields(&header[1], &header[2]);
    let get = |k: &str| {
        keys.iter()
            .position(|x| x.eq_ignore_ascii_case(k))
            .and_then(|i| values.get(i).copied())
    };
    let rate: f64 = get("DataRate")
        .and_then(|v| v.parse().ok())
        .filter(|r: &f64| r.is_finite() && *r > 0.0)
        .ok_or_else(|| err(3, "DataRate is missing or not a positive number"))?;
    let n_markers: usize = get("NumMarkers")
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| err(3, "NumMarkers is missing or not a number"))?;
    let declared_frames: Option<usize> = get("NumFrames").and_then(|v| v.parse().ok());
    let units = get("Units").unwrap_or("mm");
    let scale = length_scale(units)
        .ok_or_else(|| err(3, format!("unknown Units '{units}' (mm, cm or m)")))?;

    let label_fields: Vec<&str> = header[3].split('\t').collect();
    if label_fields.len() < 2 || !label_fields[0].trim().starts_with("Frame") {
        return Err(err(4, "the marker label line does not start with Frame#"));
    }
    let mut labels: Vec<String> = label_fields[2..]
        .iter()
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    if labels.len() < n_markers {
        return Err(err(
            4,
            format!(
                "NumMarkers is {n_markers} but the label line names {}",
                labels.len()
            ),
        ));
    }
    labels.truncate(n_markers);
    Ok(TrcHeader {
        rate,
        n_markers,
        declared_frames,
        scale,
        labels,
    })
}

/// What the rows read say against the header: NumFrames against the rows, and a last row cut
/// short (fewer fields than the row before it).
fn count_warnings(
    declared_frames: Option<usize>,
    rows: usize,
    before_last_fields: Option<usize>,
    last_fields: Option<usize>,
) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(d) = declared_frames {
        if d > rows {
            out.push(format!(
                "NumFrames says {d}, the file holds {rows} rows: the file is truncated or its header is wrong"
            ));
        } else if d != rows {
            out.push(format!("NumFrames says {d}, the file holds {rows} rows"));
        }
    }
    if let (Some(b), Some(l)) = (before_last_fields, last_fields) {
        if l < b {
            out.push(format!(
                "the last row has {l} fields, the row before it {b}: the file is cut inside its last row (its missing markers read as gaps)"
            ));
        }
    }
    out
}

/// Tab-separated fields of a block's last non-blank line and of the line before it.
fn last_two_row_fields(block: &[u8]) -> (Option<usize>, Option<usize>) {
    let mut rows = block
        .rsplit(|&b| b == b'\n')
        .filter(|r| !r.trim_ascii().is_empty())
        .map(|r| memchr::memchr_iter(b'\t', r).count() + 1);
    let last = rows.next();
    (rows.next(), last)
}

struct RowContext<'a> {
    n_markers: usize,
    scale: f64,
    labels: &'a [String],
}

/// Rows parsed from a piece of a block.
#[derive(Default)]
struct Parsed {
    positions: Vec<DVec3>,
    rows: usize,
    /// The time of the piece's first row.
    first_time: Option<Result<f64, TextError>>,
    /// Each row's time (NaN where it is not a number, past the trial's first row).
    times: Vec<f64>,
}

/// The rate the rows are at: DataRate, unless the Time column follows another (a file
/// resampled without its header: OpenSim's `std_walking5_markers.trc` says 250 Hz and steps
/// by 0.04 s); then the column's, as OpenSim (which reads the column) has it. A row's time
/// follows a rate when it is within half a frame of the first row's time plus its frames; a
/// rate is followed when nine rows in ten do (the column's rounding to the millisecond is
/// not another rate). Rows off the rate are said.
fn rate_from_times(declared_hz: f64, times: &[f64], warnings: &mut Vec<String>) -> f64 {
    let t0 = times.first().copied().unwrap_or(f64::NAN);
    let off = |rate: f64| -> Vec<usize> {
        let half = 0.5 / rate;
        (0..times.len())
            .filter(|&i| {
                let d = (times[i] - t0 - i as f64 / rate).abs();
                d.is_nan() || d >= half
            })
            .collect()
    };
    let follows = |off: &[usize]| off.len() * 10 <= times.len();
    let say_off = |off: &[usize], rate: f64, warnings: &mut Vec<String>| {
        if let Some(&row) = off.first() {
            warnings.push(format!(
                "{} of {} rows' times are off the {rate} Hz frame grid (first at data row {}): \
                 frames are taken as evenly spaced",
                off.len(),
                times.len(),
                row + 1
            ));
        }
    };
    if times.len() < 3 || !t0.is_finite() {
        return declared_hz;
    }
    let declared_off = off(declared_hz);
    if follows(&declared_off) {
        say_off(&declared_off, declared_hz, warnings);
        return declared_hz;
    }
    let mut dt: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite())
        .collect();
    let mid = dt.len() / 2;
    let median = if dt.is_empty() {
        f64::NAN
    } else {
        *dt.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let from_times = crate::io::snap_rate_hz(1.0 / median);
    if median > 0.0 && from_times.is_finite() {
        let column_off = off(from_times);
        if follows(&column_off) {
            warnings.push(format!(
                "DataRate says {declared_hz} Hz but the Time column steps by {} s \
                 ({from_times} Hz): the column's rate is used",
                (median * 1e6).round() / 1e6
            ));
            say_off(&column_off, from_times, warnings);
            return from_times;
        }
    }
    warnings.push(format!(
        "the Time column follows neither DataRate ({declared_hz} Hz) nor a regular step: \
         DataRate is used"
    ));
    declared_hz
}

/// A block cut into pieces of whole lines (four per thread), each with the number of its first
/// line and its count of line ends.
fn split_lines(block: &[u8], first_line: usize) -> Vec<(&[u8], usize, usize)> {
    if block.len() < PARALLEL_BYTES {
        return vec![(block, first_line, count_lines(block))];
    }
    let n = rayon::current_num_threads().max(1) * 4;
    let step = block.len().div_ceil(n);
    let mut out = Vec::with_capacity(n);
    let (mut at, mut line) = (0, first_line);
    while at < block.len() {
        let end = (at + step).min(block.len());
        let end = match memchr::memchr(b'\n', &block[end..]) {
            Some(i) if end < block.len() => end + i + 1,
            _ => block.len(),
        };
        let lines = count_lines(&block[at..end]);
        out.push((&block[at..end], line, lines));
        line += lines;
        at = end;
    }
    out
}

/// The rows of a piece of `lines` line ends whose first line is `first_line`, into `out`
/// (emptied first, its memory kept).
fn parse_rows(
    piece: &[u8],
    first_line: usize,
    lines: usize,
    ctx: &RowContext,
    out: &mut Parsed,
) -> Result<(), TextError> {
    let text = utf8(piece, first_line)?;
    let n = ctx.n_markers;
    out.positions.clear();
    out.times.clear();
    out.rows = 0;
    out.first_time = None;
    out.positions
        .reserve(lines.saturating_add(1).saturating_mul(n));
    out.times.reserve(lines.saturating_add(1));
    for (k, row) in text.split('\n').enumerate() {
        let row = row.strip_suffix('\r').unwrap_or(row);
        if row.trim().is_empty() {
            continue;
        }
        if !fast_row(row.as_bytes(), ctx, out) {
            slow_row(row, first_line + k, ctx, out)?;
        }
        out.rows += 1;
    }
    Ok(())
}

/// A marker's sample, scaled to metres; missing (NaN) when a coordinate is not a number or all are 0.
fn push_position(out: &mut Parsed, xyz: [f64; 3], scale: f64) {
    let p = DVec3::from_array(xyz);
    let missing = !p.is_finite() || p == DVec3::ZERO;
    out.positions
        .push(if missing { DVec3::NAN } else { p * scale });
}

/// A data row read in one pass over its bytes, when its time and every coordinate are plain
/// decimals, empty, or padded with spaces (what marker files are made of): the values
/// [`slow_row`] gives, bit for bit, as both read a number as
/// [`crate::io::lines::plain_decimal`] does. `false`, with nothing pushed, for any other row
/// (the slow path then reads it and says what is wrong).
fn fast_row(row: &[u8], ctx: &RowContext, out: &mut Parsed) -> bool {
    // Past Frame#.
    let Some(mut at) = memchr::memchr(b'\t', row).map(|i| i + 1) else {
        return false;
    };
    let Some(Some(t)) = next_plain_field(row, &mut at) else {
        return false;
    };
    let start = out.positions.len();
    for _ in 0..ctx.n_markers {
        let mut xyz = [f64::NAN; 3];
        for v in &mut xyz {
            match next_plain_field(row, &mut at) {
                Some(None) => {}
                Some(Some(x)) => *v = x,
                None => {
                    out.positions.truncate(start);
                    return false;
                }
            }
        }
        push_position(out, xyz, ctx.scale);
    }
    if out.rows == 0 {
        out.first_time = Some(Ok(t));
    }
    out.times.push(t);
    true
}

/// A data row by fields between tabs, each trimmed and read by [`parse_f64`]: every dialect,
/// with the line and the marker of a value that is not a number.
fn slow_row(
    row: &str,
    line_no: usize,
    ctx: &RowContext,
    out: &mut Parsed,
) -> Result<(), TextError> {
    let n = ctx.n_markers;
    let mut fields = tab_fields(row);
    fields.next(); // Frame#
    let time = fields
        .next()
        .ok_or_else(|| err(line_no, "a data row needs Frame# and Time"))?;
    let t = parse_f64(time);
    if out.rows == 0 {
        // The trial's first row's time must be a number.
        out.first_time =
            Some(t.ok_or_else(|| err(line_no, format!("time '{time}' is not a number"))));
    }
    out.times.push(t.unwrap_or(f64::NAN));
    for m in 0..n {
        let mut xyz = [f64::NAN; 3];
        for (axis, v) in xyz.iter_mut().enumerate() {
            let Some(s) = fields.next() else {
                continue;
            };
            if s.is_empty() {
                continue;
            }
            *v = parse_f64(s).ok_or_else(|| {
                err(
                    line_no,
                    format!(
                        "marker {} {}: '{s}' is not a number",
                        ctx.labels[m],
                        ["X", "Y", "Z"][axis]
                    ),
                )
            })?;
        }
        push_position(out, xyz, ctx.scale);
    }
    Ok(())
}

/// Writes markers as a TRC file in millimetres with Y up (OpenSim's convention, which `read`
/// assumes): a Z-up trial is turned −90° about x ((x, y, z) → (x, z, −y)), an X-up one about z.
/// Missing samples are written as empty fields.
pub fn write(trial: &Trial) -> String {
    let mut out = Vec::new();
    // Writing into memory cannot fail, and the text is ASCII and labels (UTF-8).
    let _ = write_to(trial, &mut out);
    String::from_utf8(out).unwrap_or_default()
}

/// [`write`] streamed into `out`, a frame at a time.
pub fn write_to(trial: &Trial, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let m = &trial.markers;
    let to_y_up = |p: DVec3| match trial.vertical_axis {
        Axis::Y => p,
        Axis::Z => DVec3::new(p.x, p.z, -p.y),
        Axis::X => DVec3::new(-p.y, p.x, p.z),
    };
    let mut s = String::new();
    s += "PathFileType\t4\t(X/Y/Z)\tlocoproof.trc\n";
    s += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
    s += &format!(
        "{r}\t{r}\t{n}\t{k}\tmm\t{r}\t1\t{n}\n",
        r = trial.point_rate_hz,
        n = m.frames,
        k = m.count()
    );
    s += "Frame#\tTime";
    for l in &m.labels {
        s += &format!("\t{l}\t\t");
    }
    s += "\n\t";
    for i in 1..=m.count() {
        s += &format!("\tX{i}\tY{i}\tZ{i}");
    }
    s += "\n\n";
    out.write_all(s.as_bytes())?;
    let mut row = String::new();
    for f in 0..m.frames {
        use std::fmt::Write as _;
        row.clear();
        let _ = write!(row, "{}\t{:.6}", f + 1, trial.frame_time_s(f));
        for k in 0..m.count() {
            let p = to_y_up(m.at(f, k)) * 1000.0;
            if p.is_finite() {
                let _ = write!(row, "\t{:.5}\t{:.5}\t{:.5}", p.x, p.y, p.z);
            } else {
                row += "\t\t\t";
            }
        }
        row += "\n";
        out.write_all(row.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass reading of a row gives the general path's values to the bit, and leaves
    /// to it (having pushed nothing) every row it does not read.
    #[test]
    fn the_fast_row_is_the_slow_row() {
        let labels = vec!["A".to_string(), "B".to_string()];
        let ctx = RowContext {
            n_markers: 2,
            scale: 1e-3,
            labels: &labels,
        };
        let rows = [
            (
                "1\t0.000000\t617.247620\t1055.275020\t-170.781980\t1\t2\t3",
                true,
            ),
            ("2\t0.01\t 617.2 \t  \t+3.25\t\t\t", true),
            ("3\t0.02\t0\t0\t0\t-0\t4.5\t6", true),
            ("4\t0.03\t1.5", true),
            ("5\t0.04\t1\t2\t3\t4\t5\t6\textra\tfields", true),
            ("x\t0.05\t1\t2\t3\t4\t5\t6", true),
            ("6\t0.06\tNaN\t2\t3\t4\t5\t6", false),
            ("7\t0.07\t1e3\t2\t3\t4\t5\t6", false),
            ("8\t0.08\t1.\t2\t3\t4\t5\t6", false),
            ("9\t0.09\t.5\t2\t3\t4\t5\t6", false),
            ("10\t\t1\t2\t3\t4\t5\t6", false),
            ("11\t0.11\t1\t2\t3\t4\t5\t12345678901234567890", false),
            ("12\t0.12\t1\u{a0}\t2\t3\t4\t5\t6", false),
            ("13\t0.13\t1\t2\x0c\t3\t4\t5\t6", false),
            ("14\t0.14\t+5\t  -0.5  \t-0\t123456.123456789\t \t", true),
            ("15\t 0.15\t-\t2\t3\t4\t5\t6", false),
            ("16\t0.16\t1 2\t2\t3\t4\t5\t6", false),
            ("17\t0.17\t-.5\t2\t3\t4\t5\t6", false),
            ("18\t0.18\t9007199254740993\t2\t3\t4\t5\t6", false),
            ("19\t0.19\t1\t2\t3\t4\t5\t6\t", true),
            ("20\t", false),
            ("21", false),
            ("22\t0.22\t1E-3\t-2.5e+2\tinf\t4\t5\t6", false),
            ("23\t0.23\t1e\t2\t3\t4\t5\t6", false),
            ("24\t0.24\t0x10\t2\t3\t4\t5\t6", false),
            ("25\tNaN\t1\t2\t3\t4\t5\t6", false),
        ];
        for (row, fast) in rows {
            for first in [true, false] {
                let (mut a, mut b) = (Parsed::default(), Parsed::default());
                if !first {
                    a.rows = 1;
                    b.rows = 1;
                }
                let took = fast_row(row.as_bytes(), &ctx, &mut a);
                assert_eq!(took, fast, "{row:?}");
                if !took {
                    assert!(a.positions.is_empty() && a.times.is_empty(), "{row:?}");
                    continue;
                }
                slow_row(row, 1, &ctx, &mut b).unwrap();
                let bits = |p: &Parsed| -> Vec<u64> {
                    p.times
                        .iter()
                        .chain(p.positions.iter().flat_map(|v| v.as_ref()))
                        .map(|x| x.to_bits())
                        .collect()
                };
                assert_eq!(bits(&a), bits(&b), "{row:?}");
                assert_eq!(
                    a.first_time.map(|r| r.map(f64::to_bits).ok()),
                    b.first_time.map(|r| r.map(f64::to_bits).ok()),
                    "{row:?}"
                );
            }
        }
    }
}
