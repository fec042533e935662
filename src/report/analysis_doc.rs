//! The `analyze --json` document, serialized as it is written: nothing of the per-frame series
//! is copied into a JSON tree, so an hour of capture goes to the file in bounded memory. Joint
//! loads in the joint frames are computed frame by frame while they are written.
//!
//! `every` keeps one frame in `every` for the series (the time column says which); `summary`
//! leaves the series out (the scalars, events, plates, checks and verdict stay).
//!
//! The per-frame loads and moments are written rounded to single precision, in the shortest form
//! that reads back to that `f32` (7 significant digits, a relative error below 6e-8: finer than
//! any capture measures, and half the bytes of an hour's document); the time column and the
//! scalars keep double precision.

use glam::DVec3;
use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};
use serde_json::json;

use crate::dynamics::analysis::Analysis;
use crate::dynamics::joints::{JointLoad, LazyFrames};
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

/// Every `k`-th value of a series (NaN becomes null).
struct Thin<'a, T>(&'a [T], usize);

/// A JSON array of `n` elements, each written by `elem(i, out)`, formatted in parallel blocks
/// (an hour of capture has millions of numbers) and handed to the serializer as raw JSON.
fn raw_array<S: Serializer>(
    s: S,
    n: usize,
    elem: impl Fn(usize, &mut Vec<u8>) + Sync,
) -> Result<S::Ok, S::Error> {
    use rayon::prelude::*;
    const BLOCK: usize = 16_384;
    let blocks: Vec<Vec<u8>> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut out = Vec::with_capacity(BLOCK * 24);
            for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                if i > 0 {
                    out.push(b',');
                }
                elem(i, &mut out);
            }
            out
        })
        .collect();
    let mut text = Vec::with_capacity(blocks.iter().map(Vec::len).sum::<usize>() + 2);
    text.push(b'[');
    for b in blocks {
        text.extend(b);
    }
    text.push(b']');
    // Only digits, signs, dots, 'e', commas, brackets and "null": valid UTF-8 and JSON.
    let text = String::from_utf8(text).map_err(serde::ser::Error::custom)?;
    // SAFETY: `text` is one JSON array with no surrounding whitespace, written above from
    // `number`, `vector`, `Times` and the element writers, which emit only finite shortest-form floats,
    // `null`, `[`, `]` and `,`. (`from_string` would parse it again to check it: a quarter of the
    // time of an hour's document; debug builds still check it.)
    let raw = unsafe { serde_json::value::RawValue::from_string_unchecked(text) };
    raw.serialize(s)
}

/// A per-frame value rounded to single precision (see the module's note); a finite value beyond
/// `f32`'s range keeps its double form, NaN and infinities are `null`.
fn number(v: f64, out: &mut Vec<u8>) {
    let single = v as f32;
    if single.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(single).as_bytes());
    } else if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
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

impl Serialize for Thin<'_, f64> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.1.max(1);
        raw_array(s, self.0.len().div_ceil(k), |i, out| {
            number(self.0[i * k], out)
        })
    }
}

/// The time column, in double precision (an hour at a high rate needs more than 7 digits).
struct Times<'a>(&'a [f64], usize);

impl Serialize for Times<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.1.max(1);
        raw_array(s, self.0.len().div_ceil(k), |i, out| {
            let v = self.0[i * k];
            if v.is_finite() {
                out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
            } else {
                out.extend_from_slice(b"null");
            }
        })
    }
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

impl Serialize for Thin<'_, DVec3> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.1.max(1);
        raw_array(s, self.0.len().div_ceil(k), |i, out| {
            vector(self.0[i * k], out)
        })
    }
}

/// The sagittal moments of one side.
struct Sag<'a>(&'a Sagittal, usize);

impl Serialize for Sag<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(3))?;
        m.serialize_entry("hip", &Thin(&self.0.hip, self.1))?;
        m.serialize_entry("knee", &Thin(&self.0.knee, self.1))?;
        m.serialize_entry("ankle", &Thin(&self.0.ankle, self.1))?;
        m.end()
    }
}

/// A load resolved in its joint's frame, frame by frame as it is written.
struct InJointFrame<'a> {
    values: &'a [DVec3],
    proximal: &'a str,
    frames: &'a LazyFrames<'a>,
    every: usize,
}

impl Serialize for InJointFrame<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.every.max(1);
        let frame = self.frames.resolve(self.proximal);
        raw_array(s, self.values.len().div_ceil(k), |j, out| {
            let i = j * k;
            let r = frame.as_ref().map(|f| f.frame(i));
            vector(
                r.map_or(DVec3::NAN, |r| r.transpose() * self.values[i]),
                out,
            )
        })
    }
}

/// Every joint's load, by name.
struct Joints<'a> {
    joints: &'a [JointLoad],
    frames: &'a LazyFrames<'a>,
    every: usize,
}

impl Serialize for Joints<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.joints.len()))?;
        for j in self.joints {
            m.serialize_entry(&j.name, &JointDoc { j, parent: self })?;
        }
        m.end()
    }
}

struct JointDoc<'a> {
    j: &'a JointLoad,
    parent: &'a Joints<'a>,
}

impl Serialize for JointDoc<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (j, every, frames) = (self.j, self.parent.every, self.parent.frames);
        let joint = |values| InJointFrame {
            values,
            proximal: &j.proximal,
            frames,
            every,
        };
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry("proximal", &j.proximal)?;
        m.serialize_entry("distal", &j.distal)?;
        m.serialize_entry("force_n", &Thin(&j.force_n, every))?;
        m.serialize_entry("moment_nm", &Thin(&j.moment_nm, every))?;
        m.serialize_entry("force_joint_n", &joint(&j.force_n))?;
        m.serialize_entry("moment_joint_nm", &joint(&j.moment_nm))?;
        m.end()
    }
}

impl AnalysisDoc<'_> {
    /// The document's scalars, events, plates, checks and verdict (everything but the series).
    fn head_entries<M: SerializeMap>(&self, m: &mut M) -> Result<(), M::Error> {
        let a = self.a;
        let k = self.opts.every.max(1);
        m.serialize_entry("rate_hz", &a.rate_hz)?;
        m.serialize_entry("frames", &a.time_s.len())?;
        m.serialize_entry("every", &k)?;
        m.serialize_entry("body_weight_n", &a.body_weight_n)?;
        m.serialize_entry("mass_kg", &a.model.body.mass_kg)?;
        m.serialize_entry("mass_source", &a.model.body.mass_source)?;
        m.serialize_entry("gait", &a.validation.gait)?;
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
            &a.plates_mass
                .as_ref()
                .map(|(kg, w)| json!({"mass_kg": kg, "windows_s": w})),
        )?;
        m.serialize_entry(
            "events",
            &json!({"method": a.events_method, "left": a.events.left, "right": a.events.right}),
        )?;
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

impl Serialize for AnalysisDoc<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let a = self.a;
        let k = self.opts.every.max(1);
        let mut m = s.serialize_map(None)?;
        self.head_entries(&mut m)?;
        if self.opts.summary {
            return m.end();
        }
        m.serialize_entry("time_s", &Times(&a.time_s, k))?;
        let e = &a.estimate;
        struct Grf<'a>(&'a Analysis, usize);
        impl Serialize for Grf<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let (a, k) = (self.0, self.1);
                let e = &a.estimate;
                let mut m = s.serialize_map(None)?;
                struct Est<'a>(&'a crate::dynamics::Estimate, usize);
                impl Serialize for Est<'_> {
                    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                        let (e, k) = (self.0, self.1);
                        let mut m = s.serialize_map(Some(4))?;
                        m.serialize_entry("left", &Thin(&e.left_n, k))?;
                        m.serialize_entry("right", &Thin(&e.right_n, k))?;
                        m.serialize_entry("double_support", &Thin(&e.double_support, k))?;
                        m.serialize_entry(
                            "unbalanced_moment_nm",
                            &Thin(&e.unbalanced_moment_nm, k),
                        )?;
                        m.end()
                    }
                }
                m.serialize_entry("estimated", &Est(e, k))?;
                if let Some(p) = &a.measured {
                    struct Meas<'a>(&'a crate::dynamics::contacts::FeetGrf, usize);
                    impl Serialize for Meas<'_> {
                        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                            let mut m = s.serialize_map(Some(2))?;
                            m.serialize_entry("left", &Thin(&self.0.left, self.1))?;
                            m.serialize_entry("right", &Thin(&self.0.right, self.1))?;
                            m.end()
                        }
                    }
                    m.serialize_entry("measured", &Meas(p, k))?;
                }
                m.end()
            }
        }
        let _ = e;
        m.serialize_entry("grf", &Grf(a, k))?;
        struct Moments<'a>(&'a Analysis, usize);
        impl Serialize for Moments<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let (a, k) = (self.0, self.1);
                let mut m = s.serialize_map(None)?;
                struct Pair<'a>(&'a (Sagittal, Sagittal), usize);
                impl Serialize for Pair<'_> {
                    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                        let mut m = s.serialize_map(Some(2))?;
                        m.serialize_entry("left", &Sag(&self.0 .0, self.1))?;
                        m.serialize_entry("right", &Sag(&self.0 .1, self.1))?;
                        m.end()
                    }
                }
                m.serialize_entry("estimated", &Pair(&a.moments_estimated, k))?;
                if let Some(p) = &a.moments_measured {
                    m.serialize_entry("measured", &Pair(p, k))?;
                }
                m.end()
            }
        }
        m.serialize_entry("moments", &Moments(a, k))?;
        let frames = LazyFrames::new(&a.model, a.up);
        struct JointsDoc<'a>(&'a Analysis, &'a LazyFrames<'a>, usize);
        impl Serialize for JointsDoc<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let (a, frames, every) = (self.0, self.1, self.2);
                let mut m = s.serialize_map(None)?;
                m.serialize_entry(
                    "frame",
                    "lab; *_joint: the proximal segment's x anterior, y proximal, z right",
                )?;
                m.serialize_entry(
                    "estimated",
                    &Joints {
                        joints: &a.joints_estimated,
                        frames,
                        every,
                    },
                )?;
                if let Some(j) = &a.joints_measured {
                    m.serialize_entry(
                        "measured",
                        &Joints {
                            joints: j,
                            frames,
                            every,
                        },
                    )?;
                }
                m.end()
            }
        }
        m.serialize_entry("joints", &JointsDoc(a, &frames, k))?;
        if a.moments_measured.is_some() {
            struct Residuals<'a>(&'a Analysis, usize);
            impl Serialize for Residuals<'_> {
                fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                    let mut m = s.serialize_map(Some(2))?;
                    m.serialize_entry("force_n", &Thin(&self.0.residual_force_n, self.1))?;
                    m.serialize_entry("moment_nm", &Thin(&self.0.residual_moment_nm, self.1))?;
                    m.end()
                }
            }
            m.serialize_entry("residuals", &Residuals(a, k))?;
        }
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

impl Stream<'_> {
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
    /// The same bytes as [`raw_array`].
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
        use rayon::prelude::*;
        self.open()?;
        let mut rotations = Vec::new();
        for j in joints {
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
            let frame = frames.resolve(&j.proximal);
            let n = j.force_n.len().div_ceil(k);
            rotations.clear();
            rotations.par_extend(
                (0..n)
                    .into_par_iter()
                    .map(|jj| frame.as_ref().map(|f| f.frame(jj * k))),
            );
            for (key, values) in [
                ("force_joint_n", &j.force_n),
                ("moment_joint_nm", &j.moment_nm),
            ] {
                self.key(key)?;
                self.array(n, |jj, out| {
                    let r = rotations[jj];
                    vector(
                        r.map_or(DVec3::NAN, |r| r.transpose() * values[jj * k]),
                        out,
                    )
                })?;
            }
            self.close()?;
        }
        self.close()
    }
}

impl AnalysisDoc<'_> {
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
        let mut s = Stream {
            w,
            pool: Vec::new(),
            first: vec![head.len() <= 1],
        };
        let (a, k) = (self.a, self.opts.every.max(1));
        if !self.opts.summary {
            s.key("time_s")?;
            s.array(a.time_s.len().div_ceil(k), |i, out| {
                let v = a.time_s[i * k];
                if v.is_finite() {
                    out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
                } else {
                    out.extend_from_slice(b"null");
                }
            })?;
            s.key("grf")?;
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
            s.close()?;
            s.key("moments")?;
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
            s.close()?;
            let frames = LazyFrames::new(&a.model, a.up);
            s.key("joints")?;
            s.open()?;
            s.key("frame")?;
            s.value("lab; *_joint: the proximal segment's x anterior, y proximal, z right")?;
            s.key("estimated")?;
            s.joints(&a.joints_estimated, &frames, k)?;
            if let Some(j) = &a.joints_measured {
                s.key("measured")?;
                s.joints(j, &frames, k)?;
            }
            s.close()?;
            if a.moments_measured.is_some() {
                s.key("residuals")?;
                s.open()?;
                s.key("force_n")?;
                s.vectors(&a.residual_force_n, k)?;
                s.key("moment_nm")?;
                s.vectors(&a.residual_moment_nm, k)?;
                s.close()?;
            }
        }
        s.w.write_all(b"}")
    }
}
