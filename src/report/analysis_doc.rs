//! The `analyze --json` document, serialized as it is written: nothing of the per-frame series
//! is copied into a JSON tree, so an hour of capture goes to the file in bounded memory. Joint
//! loads in the joint frames are computed frame by frame while they are written.
//!
//! `every` keeps one frame in `every` for the series (the time column says which); `summary`
//! leaves the series out (the scalars, events, plates, checks and verdict stay).
//!
//! The per-frame loads and moments are written to a fixed step of 0.0001 (N or N·m: a tenth of a
//! millinewton, a thousand times finer than a force plate resolves), trailing zeros dropped: an
//! integer formatted into the output (an hour's document 518 MB, against 673 MB in the shortest
//! single-precision form). The time column and the scalars keep double precision.

use glam::DVec3;
use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};
use serde_json::json;

use crate::dynamics::analysis::Analysis;
use crate::dynamics::joints::{JointLoad, LazyFrames, MadeFrames};
use crate::dynamics::Sagittal;

/// What of the analysis the document holds.
#[derive(Clone, Copy, Debug)]
pub struct DocOptions {
    /// One frame in `every` for the per-frame series (1: all).
    pub every: usize,
    /// Leave the per-frame series out.
    pub summary: bool,
}

impl Default for DocOptions {
    fn default() -> Self {
        DocOptions {
            every: 1,
            summary: false,
        }
    }
}

/// The document of one analysis.
pub struct AnalysisDoc<'a> {
    pub a: &'a Analysis,
    pub opts: DocOptions,
}

/// Every `k`-th value of a boolean series.
struct Thin<'a, T>(&'a [T], usize);

/// The step the per-frame loads and moments are written to (N or N·m; see the module's note).
pub const LOAD_STEP: f64 = 1e-4;

/// A per-frame value to the nearest [`LOAD_STEP`], trailing zeros dropped (`-12.3456`, `0.5`,
/// `0`); a value too large for that (beyond 9e11) keeps its shortest double form; NaN and
/// infinities are `null`.
fn number(v: f64, out: &mut Vec<u8>) {
    let x = v * 1e4;
    if x.abs() < 9e15 {
        // Rounded half away from zero, as `f64::round` (a library call on baseline x86-64);
        // `x - trunc(x)` is exact.
        let t = x as i64;
        let r = x - t as f64;
        fixed(t + i64::from(r >= 0.5) - i64::from(r <= -0.5), out);
    } else if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// "00", "01" … "99".
const PAIRS: &[u8; 200] = b"\
    0001020304050607080910111213141516171819\
    2021222324252627282930313233343536373839\
    4041424344454647484950515253545556575859\
    6061626364656667686970717273747576777879\
    8081828384858687888990919293949596979899";

/// `steps` ten-thousandths (|steps| < 9e15) written as a decimal, two digits at a time, into a
/// buffer appended whole and cut to its length (a copy of each number's own length went through
/// `memcpy`, an eighth of an hour's writing).
fn fixed(steps: i64, out: &mut Vec<u8>) {
    let abs = steps.unsigned_abs();
    let (mut int, frac) = (abs / 10_000, (abs % 10_000) as usize);
    // Sign, at most 12 integer digits, the point and 4 fraction digits.
    let mut buf = [b'-'; 24];
    let sign = usize::from(steps < 0);
    let mut end = sign + int.checked_ilog10().map_or(1, |d| d as usize + 1);
    let mut at = end;
    while int >= 100 {
        let p = (int % 100) as usize * 2;
        int /= 100;
        at -= 2;
        buf[at..at + 2].copy_from_slice(&PAIRS[p..p + 2]);
    }
    if int >= 10 {
        let p = int as usize * 2;
        buf[at - 2..at].copy_from_slice(&PAIRS[p..p + 2]);
    } else {
        buf[at - 1] = b'0' + int as u8;
    }
    if frac != 0 {
        let (hi, lo) = (frac / 100 * 2, frac % 100 * 2);
        buf[end] = b'.';
        buf[end + 1..end + 3].copy_from_slice(&PAIRS[hi..hi + 2]);
        buf[end + 3..end + 5].copy_from_slice(&PAIRS[lo..lo + 2]);
        // Trailing zeros dropped.
        end += 5
            - usize::from(frac % 10 == 0)
            - usize::from(frac % 100 == 0)
            - usize::from(frac % 1000 == 0);
    }
    let start = out.len();
    out.extend_from_slice(&buf);
    out.truncate(start + end);
}

/// What a JSON reader gets back, in double precision, for a per-frame value `v` (the text
/// [`number`] writes, parsed; NaN for `null`).
pub fn as_written(v: f64) -> f64 {
    let mut text = Vec::new();
    number(v, &mut text);
    std::str::from_utf8(&text)
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(f64::NAN)
}

impl Serialize for Thin<'_, bool> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(None)?;
        for v in self.0.iter().step_by(self.1.max(1)) {
            seq.serialize_element(v)?;
        }
        seq.end()
    }
}

fn vector(v: DVec3, out: &mut Vec<u8>) {
    out.push(b'[');
    number(v.x, out);
    out.push(b',');
    number(v.y, out);
    out.push(b',');
    number(v.z, out);
    out.push(b']');
}

/// A time, in double precision (an hour at a high rate needs more than 7 digits).
fn time(v: f64, out: &mut Vec<u8>) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

impl AnalysisDoc<'_> {
    /// The document's scalars, events, plates, checks and verdict (everything but the series).
    fn head_entries<M: SerializeMap>(&self, m: &mut M) -> Result<(), M::Error> {
        let a = self.a;
        let k = self.opts.every.max(1);
        m.serialize_entry("rate_hz", &a.rate_hz)?;
        // The low-pass the centres got (a run's is its running cut-off, not the option's).
        m.serialize_entry("cutoff_hz", &a.model.cutoff_hz)?;
        m.serialize_entry("frames", &a.time_s.len())?;
        m.serialize_entry("every", &k)?;
        m.serialize_entry("body_weight_n", &a.body_weight_n)?;
        m.serialize_entry("mass_kg", &a.model.body.mass_kg)?;
        m.serialize_entry("mass_source", &a.model.body.mass_source)?;
        m.serialize_entry("gait", &a.validation.gait)?;
        m.serialize_entry("bouts", &a.bouts)?;
        m.serialize_entry(
            "progression",
            &[a.progression.x, a.progression.y, a.progression.z],
        )?;
        m.serialize_entry("up", &[a.up.x, a.up.y, a.up.z])?;
        let notes: Vec<&String> = a.model.notes.iter().chain(&a.model.body.notes).collect();
        m.serialize_entry("notes", &notes)?;
        m.serialize_entry(
            "plates",
            &a.measured
                .as_ref()
                .map(|p| json!({"contacts": p.contacts, "stances": p.stances})),
        )?;
        m.serialize_entry(
            "plates_mass",
            &a.plates_mass.as_ref().map(
                |p| json!({"mass_kg": p.mass_kg, "windows_s": p.windows_s, "weighing": p.weighing}),
            ),
        )?;
        m.serialize_entry(
            "events",
            &json!({"method": a.events_method, "left": a.events.left, "right": a.events.right}),
        )?;
        m.serialize_entry("temporal_spatial", &a.temporal_spatial)?;
        let v = &a.validation;
        m.serialize_entry(
            "validation",
            &json!({
                "rmse_n": v.rmse.as_ref().map(|r| json!({"left": r.left_n, "right": r.right_n, "double_support": r.double_support_n})),
                "rmse_bw": v.rmse.as_ref().map(|r| json!({"left": r.left_bw, "right": r.right_bw})),
                "rmse_frames": v.rmse.as_ref().map(|r| json!({"left": r.left_frames, "right": r.right_frames})),
                "components": ["vertical", "fore_aft", "lateral"],
                "checks": v.checks,
                "verdict": v.verdict,
                "reasons": v.reasons,
                "notes": v.notes,
            }),
        )?;
        Ok(())
    }
}

/// The head alone, as a JSON object.
struct Head<'a>(&'a AnalysisDoc<'a>);

impl Serialize for Head<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        self.0.head_entries(&mut m)?;
        m.end()
    }
}

/// A compact JSON writer for the series: keys and small values through `serde_json`, arrays
/// formatted in parallel blocks into buffers that are reused, and written in order.
struct Stream<'w> {
    w: &'w mut dyn std::io::Write,
    pool: Vec<Vec<u8>>,
    /// Per open object: whether no key was written in it yet.
    first: Vec<bool>,
}

impl<'w> Stream<'w> {
    /// A writer into `w`; `first`: nothing was written yet in the object it continues.
    fn new(w: &'w mut dyn std::io::Write, first: bool) -> Stream<'w> {
        Stream {
            w,
            pool: Vec::new(),
            first: vec![first],
        }
    }
    fn open(&mut self) -> std::io::Result<()> {
        self.first.push(true);
        self.w.write_all(b"{")
    }
    fn close(&mut self) -> std::io::Result<()> {
        self.first.pop();
        self.w.write_all(b"}")
    }
    fn key(&mut self, k: &str) -> std::io::Result<()> {
        if let Some(f) = self.first.last_mut() {
            if !*f {
                self.w.write_all(b",")?;
            }
            *f = false;
        }
        serde_json::to_writer(&mut *self.w, k)?;
        self.w.write_all(b":")
    }
    fn value<T: Serialize + ?Sized>(&mut self, v: &T) -> std::io::Result<()> {
        Ok(serde_json::to_writer(&mut *self.w, v)?)
    }
    /// A JSON array of `n` elements, each written by `elem(i, out)`.
    fn array(
        &mut self,
        n: usize,
        elem: impl Fn(usize, &mut Vec<u8>) + Sync,
    ) -> std::io::Result<()> {
        use rayon::prelude::*;
        const BLOCK: usize = 16_384;
        const GROUP: usize = 8;
        self.w.write_all(b"[")?;
        // Two groups of buffers: one is written while the next is formatted.
        self.pool.resize_with(2 * GROUP, Vec::new);
        let blocks = n.div_ceil(BLOCK);
        let format = |g: usize, bufs: &mut [Vec<u8>]| {
            let m = GROUP.min(blocks.saturating_sub(g));
            bufs[..m].par_iter_mut().enumerate().for_each(|(j, out)| {
                out.clear();
                let b = g + j;
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    if i > 0 {
                        out.push(b',');
                    }
                    elem(i, out);
                }
            });
            m
        };
        let (mut ready, mut next) = self.pool.split_at_mut(GROUP);
        let mut m = format(0, ready);
        let mut g = 0;
        while m > 0 {
            let w = &mut *self.w;
            let m_next = GROUP.min(blocks.saturating_sub(g + GROUP));
            // The writer stays on this thread (it need not be `Send`); the pool formats.
            let written = rayon::in_place_scope(|s| {
                let next = &mut *next;
                let format = &format;
                s.spawn(move |_| {
                    format(g + GROUP, next);
                });
                ready[..m].iter().try_for_each(|out| w.write_all(out))
            });
            written?;
            std::mem::swap(&mut ready, &mut next);
            (m, g) = (m_next, g + GROUP);
        }
        self.w.write_all(b"]")
    }
    fn numbers(&mut self, v: &[f64], k: usize) -> std::io::Result<()> {
        self.array(v.len().div_ceil(k), |i, out| number(v[i * k], out))
    }
    fn vectors(&mut self, v: &[DVec3], k: usize) -> std::io::Result<()> {
        self.array(v.len().div_ceil(k), |i, out| vector(v[i * k], out))
    }
    fn sagittal(&mut self, sg: &Sagittal, k: usize) -> std::io::Result<()> {
        self.open()?;
        for (name, v) in [("hip", &sg.hip), ("knee", &sg.knee), ("ankle", &sg.ankle)] {
            self.key(name)?;
            self.numbers(v, k)?;
        }
        self.close()
    }
    fn joints(
        &mut self,
        joints: &[JointLoad],
        frames: &LazyFrames,
        k: usize,
    ) -> std::io::Result<()> {
        self.open()?;
        // Each segment's frames once, kept while a joint still to be written is below it.
        let chains: Vec<Vec<String>> = joints
            .iter()
            .map(|j| frames.chain(&j.proximal).unwrap_or_default())
            .collect();
        let mut made = MadeFrames::new();
        for (jx, j) in joints.iter().enumerate() {
            self.key(&j.name)?;
            self.open()?;
            self.key("proximal")?;
            self.value(&j.proximal)?;
            self.key("distal")?;
            self.value(&j.distal)?;
            self.key("force_n")?;
            self.vectors(&j.force_n, k)?;
            self.key("moment_nm")?;
            self.vectors(&j.moment_nm, k)?;
            // The proximal frame once for both loads (what `InJointFrame` computes per value).
            let n = j.force_n.len().div_ceil(k);
            let rotations = frames.series(&j.proximal, k, n, &mut made);
            made.retain(|(s, _)| chains[jx + 1..].iter().any(|c| c.contains(s)));
            for (key, values) in [
                ("force_joint_n", &j.force_n),
                ("moment_joint_nm", &j.moment_nm),
            ] {
                self.key(key)?;
                self.array(n, |jj, out| {
                    let v = match &rotations {
                        Some(r) => r[jj].transpose() * values[jj * k],
                        None => DVec3::NAN,
                    };
                    vector(v, out)
                })?;
            }
            self.close()?;
        }
        self.close()
    }
}

/// One per-frame entry of the document: its key and the writer of its value.
type Entry<'s> = (
    &'static str,
    Box<dyn Fn(&mut Stream<'_>) -> std::io::Result<()> + 's>,
);

impl AnalysisDoc<'_> {
    /// The per-frame entries in the document's order (none in a summary): the one description
    /// of the series that both the streamed file and the serde value write.
    fn series(&self) -> Vec<Entry<'_>> {
        if self.opts.summary {
            return Vec::new();
        }
        let (a, k) = (self.a, self.opts.every.max(1));
        let mut out: Vec<Entry<'_>> = vec![
            (
                "time_s",
                Box::new(move |s| {
                    s.array(a.time_s.len().div_ceil(k), |i, out| {
                        time(a.time_s[i * k], out)
                    })
                }),
            ),
            (
                "grf",
                Box::new(move |s| {
                    s.open()?;
                    s.key("estimated")?;
                    s.open()?;
                    let e = &a.estimate;
                    s.key("left")?;
                    s.vectors(&e.left_n, k)?;
                    s.key("right")?;
                    s.vectors(&e.right_n, k)?;
                    s.key("double_support")?;
                    s.value(&Thin(&e.double_support, k))?;
                    s.key("unbalanced_moment_nm")?;
                    s.numbers(&e.unbalanced_moment_nm, k)?;
                    s.close()?;
                    if let Some(p) = &a.measured {
                        s.key("measured")?;
                        s.open()?;
                        s.key("left")?;
                        s.vectors(&p.left, k)?;
                        s.key("right")?;
                        s.vectors(&p.right, k)?;
                        s.close()?;
                    }
                    s.close()
                }),
            ),
            (
                "moments",
                Box::new(move |s| {
                    s.open()?;
                    for (name, pair) in [
                        ("estimated", Some(&a.moments_estimated)),
                        ("measured", a.moments_measured.as_ref()),
                    ] {
                        let Some(pair) = pair else { continue };
                        s.key(name)?;
                        s.open()?;
                        s.key("left")?;
                        s.sagittal(&pair.0, k)?;
                        s.key("right")?;
                        s.sagittal(&pair.1, k)?;
                        s.close()?;
                    }
                    s.close()
                }),
            ),
            (
                "joints",
                Box::new(move |s| {
                    let frames = LazyFrames::new(&a.model, a.up);
                    s.open()?;
                    s.key("frame")?;
                    s.value(
                        "lab; *_joint: the proximal segment's x anterior, y proximal, z right",
                    )?;
                    s.key("estimated")?;
                    s.joints(&a.joints_estimated, &frames, k)?;
                    if let Some(j) = &a.joints_measured {
                        s.key("measured")?;
                        s.joints(j, &frames, k)?;
                    }
                    s.close()
                }),
            ),
        ];
        if a.moments_measured.is_some() {
            out.push((
                "residuals",
                Box::new(move |s| {
                    s.open()?;
                    s.key("force_n")?;
                    s.vectors(&a.residual_force_n, k)?;
                    s.key("moment_nm")?;
                    s.vectors(&a.residual_moment_nm, k)?;
                    s.close()
                }),
            ));
        }
        out
    }

    /// Streams the document into `w` in compact form: the same bytes as
    /// `serde_json::to_writer(w, self)` (`tests/json_doc.rs` compares them), with no series ever
    /// held in memory as text.
    pub fn write_compact(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let head = serde_json::to_vec(&Head(self))?;
        // The head is an object: written without its closing brace, the series follow.
        let Some((b'}', head)) = head.split_last() else {
            return Err(std::io::Error::other(
                "the document's head is not an object",
            ));
        };
        w.write_all(head)?;
        let mut s = Stream::new(w, head.len() <= 1);
        for (key, write) in self.series() {
            s.key(key)?;
            write(&mut s)?;
        }
        s.w.write_all(b"}")
    }
}

/// The document as a serde value (a JSON tree for tests and small trials, pretty on stdout):
/// the head through serde, each series entry written by [`Stream`] and handed over as raw JSON.
impl Serialize for AnalysisDoc<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let mut m = s.serialize_map(None)?;
        self.head_entries(&mut m)?;
        for (key, write) in self.series() {
            let mut text = Vec::new();
            write(&mut Stream::new(&mut text, true)).map_err(S::Error::custom)?;
            let text = String::from_utf8(text).map_err(S::Error::custom)?;
            // SAFETY: `text` is one JSON value with no surrounding whitespace: `Stream` writes
            // only objects of serde-written keys and values, and arrays of `number`, `vector`
            // and `time` output (decimals, shortest-form doubles and `null`). `from_string` would
            // parse it again, a quarter of the time of an hour's document; debug builds still
            // check it (`from_string_unchecked`'s `debug_assert!`).
            #[allow(unsafe_code)]
            let raw = unsafe { serde_json::value::RawValue::from_string_unchecked(text) };
            m.serialize_entry(key, &raw)?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(v: f64) -> String {
        let mut out = Vec::new();
        number(v, &mut out);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn a_load_is_written_to_its_step() {
        for (v, want) in [
            (0.0, "0"),
            (-0.0, "0"),
            (-0.00004, "0"),
            (0.00005, "0.0001"),
            (12.0, "12"),
            (-12.3456, "-12.3456"),
            (0.5, "0.5"),
            (0.005, "0.005"),
            (1234.56789, "1234.5679"),
            (-9.99999, "-10"),
            (8.9e11, "890000000000"),
            (1e13, "10000000000000.0"),
            (f64::NAN, "null"),
            (f64::NEG_INFINITY, "null"),
        ] {
            assert_eq!(text(v), want, "{v}");
        }
        // Against the standard formatter over many magnitudes: the same value to the step.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mag = 10f64.powi((x % 14) as i32 - 4);
            let v = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * mag;
            let got: f64 = text(v).parse().unwrap();
            let want: f64 = format!("{:.4}", (v * 1e4).round() / 1e4).parse().unwrap();
            assert_eq!(got, want, "{v}");
            assert!((got - v).abs() <= 0.5 * LOAD_STEP + 1e-12 * v.abs(), "{v}");
        }
    }
}
