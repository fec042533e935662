//! The `analyze --json` document, serialized as it is written: nothing of the per-frame series
//! is copied into a JSON tree, so an hour of capture goes to the file in bounded memory. Joint
//! loads in the joint frames are computed frame by frame while they are written.
//!
//! `every` keeps one frame in `every` for the series (the time column says which); `summary`
//! leaves the series out (the scalars, events, plates, checks and verdict stay).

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
    // `number`, `vector` and the element writers, which emit only finite shortest-form floats,
    // `null`, `[`, `]` and `,`. (`from_string` would parse it again to check it: a quarter of the
    // time of an hour's document; debug builds still check it.)
    let raw = unsafe { serde_json::value::RawValue::from_string_unchecked(text) };
    raw.serialize(s)
}

fn number(v: f64, out: &mut Vec<u8>) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

impl Serialize for Thin<'_, f64> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.1.max(1);
        raw_array(s, self.0.len().div_ceil(k), |i, out| {
            number(self.0[i * k], out)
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

impl Serialize for AnalysisDoc<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let a = self.a;
        let k = self.opts.every.max(1);
        let mut m = s.serialize_map(None)?;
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
        if self.opts.summary {
            return m.end();
        }
        m.serialize_entry("time_s", &Thin(&a.time_s, k))?;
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
