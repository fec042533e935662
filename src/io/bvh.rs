//! BVH reader: joint hierarchy, channels and motion, turned into world transforms per frame and
//! virtual landmarks at the joint centres.
//!
//! Each joint's transform is `parent · T(offset) · T(position channels) · R(rotation channels in
//! the order listed)`, the usual BVH reading (Biovision; Meredith & Maddock 2001). BVH has no
//! unit field: the length unit is chosen so that the rest-pose stature is closest to 1.7 m among
//! metres, centimetres, millimetres, inches and the CMU unit (0.056444 m), and the choice is
//! reported as a warning. Y is up.
//!
//! A leading pose of its own is dropped: CMU's conversions begin with a T-pose frame, from
//! which the whole body jumps into the first captured pose (0.6–1 m); frame 0 is dropped when
//! its joints jump into frame 1 by more than [`LEADING_POSE_RATIO`] times the largest move
//! between any two later frames (and by [`LEADING_POSE_MIN_JUMP_M`] or more), said in a
//! warning; the trial then starts at the file's time of frame 1.
//!
//! The joints become virtual markers named after them (end sites `PARENT_End`); which joint is
//! the hip, knee, ankle or toe is read by [`crate::model::rig`] (names and topology). A rig has
//! no heel joint: the heel centre is the point straight below the ankle joint in the rest pose,
//! at the height of the toe tip (the sole), carried rigidly by the ankle joint's frame (BVH's
//! rest pose has every joint frame along the world's, so the point is fixed in that frame).
//! The toe centre is the toe joint's end site (its tip); for a rig with no toe joint
//! (OptiTrack's `LeftAnkle` with an end site) it is the foot's end site.

use glam::{DAffine3, DMat3, DVec3};

use crate::io::TextError;
use crate::trial::{Axis, Format, Markers, Skeleton, SkeletonJoint, Trial};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Pos(usize),
    Rot(usize),
}

struct Joint {
    name: String,
    parent: Option<usize>,
    offset: DVec3,
    channels: Vec<Channel>,
    first_channel: usize,
}

const UNITS: [(&str, f64); 5] = [
    ("metres", 1.0),
    ("centimetres", 0.01),
    ("millimetres", 0.001),
    ("inches", 0.0254),
    ("CMU units", 0.056_444),
];

/// Most joint poses (joints × frames) a file may ask for: each takes about 120 bytes (a world
/// transform and a landmark), so this is about 6 GB. Without it a few hundred kilobytes of
/// channel-less joints and one channel of motion could ask for hundreds of gigabytes.
pub const MAX_JOINT_FRAMES: usize = 50_000_000;

/// Joint poses allowed per byte of the file, beyond [`POSE_SLACK`]: a real motion stores at
/// least one channel value (two bytes or more: a digit and a space) per joint and frame, and
/// end sites add at most one pose per joint, so real files ask for well under one pose per
/// byte (131_01.bvh: 0.03).
pub const POSES_PER_BYTE: usize = 1;
/// Poses always allowed whatever the size (about 120 MB).
pub const POSE_SLACK: usize = 1 << 20;

pub fn read(text: &str) -> Result<Trial, TextError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut tokens = Tokens::new(text);
    let (l, t) = tokens.next().ok_or_else(|| err(1, "empty file".into()))?;
    if t != "HIERARCHY" {
        return Err(err(
            l,
            format!("expected HIERARCHY, found '{t}': not a BVH file"),
        ));
    }
    let h = hierarchy(&mut tokens)?;
    let (l, t) = tokens
        .next()
        .ok_or_else(|| err(0, "no MOTION section".into()))?;
    if t != "MOTION" {
        return Err(err(l, format!("expected MOTION, found '{t}'")));
    }
    let (frames, dt, needed) = motion_header(&mut tokens, &h, text.len())?;
    // Check the amount of motion data before allocating from the frame count.
    let mut values = Vec::with_capacity(needed.min(text.len() / 2 + 1));
    while let Some((line, t)) = tokens.next() {
        let v: f64 = t
            .parse()
            .map_err(|_| err(line, format!("'{t}' is not a number")))?;
        values.push(v);
    }
    let n_channels = h.channels;
    if values.len() != needed {
        let complete = values.len().checked_div(n_channels).unwrap_or(0);
        return Err(err(
            0,
            format!(
                "Frames: {frames} with {n_channels} channels needs {needed} values, the file has {} ({complete} complete frames)",
                values.len()
            ),
        ));
    }
    let world = forward_kinematics(&h.joints, &values, n_channels, frames);
    Ok(trial_of(h, world, frames, dt))
}

/// A BVH hierarchy: its joints (end sites included) in file order, which of them are end
/// sites, and the number of channels per frame.
struct Hierarchy {
    joints: Vec<Joint>,
    end_sites: Vec<usize>,
    channels: usize,
}

fn err(line: usize, why: String) -> TextError {
    TextError { line, why }
}

/// The HIERARCHY section after its keyword, up to the root's closing brace.
fn hierarchy(tokens: &mut Tokens) -> Result<Hierarchy, TextError> {
    let mut joints: Vec<Joint> = Vec::new();
    let mut end_sites = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut n_channels = 0usize;
    let mut pending: Option<(String, bool)> = None;
    loop {
        let (line, t) = tokens
            .next()
            .ok_or_else(|| err(0, "file ends inside the hierarchy".into()))?;
        match t {
            "ROOT" | "JOINT" => {
                let (_, name) = tokens
                    .next()
                    .ok_or_else(|| err(line, "joint without a name".into()))?;
                if t == "ROOT" && !joints.is_empty() && stack.is_empty() {
                    return Err(err(line, "more than one ROOT is not supported".into()));
                }
                pending = Some((name.to_string(), false));
            }
            "End" => {
                let (_, site) = tokens
                    .next()
                    .ok_or_else(|| err(line, "End without Site".into()))?;
                if site != "Site" {
                    return Err(err(
                        line,
                        format!("expected 'End Site', found 'End {site}'"),
                    ));
                }
                let parent_name = stack
                    .last()
                    .map_or("root".to_string(), |&p| joints[p].name.clone());
                pending = Some((format!("{parent_name}_End"), true));
            }
            "{" => {
                let (name, is_end) = pending
                    .take()
                    .ok_or_else(|| err(line, "'{' without a joint".into()))?;
                if joints.len() >= 10_000 {
                    return Err(err(line, "more than 10000 joints".into()));
                }
                joints.push(Joint {
                    name,
                    parent: stack.last().copied(),
                    offset: DVec3::ZERO,
                    channels: Vec::new(),
                    first_channel: n_channels,
                });
                if is_end {
                    end_sites.push(joints.len() - 1);
                }
                stack.push(joints.len() - 1);
            }
            "}" => {
                stack
                    .pop()
                    .ok_or_else(|| err(line, "unbalanced '}'".into()))?;
                if stack.is_empty() {
                    break;
                }
            }
            "OFFSET" => {
                let j = *stack
                    .last()
                    .ok_or_else(|| err(line, "OFFSET outside a joint".into()))?;
                let mut v = [0.0; 3];
                for x in &mut v {
                    *x = tokens.number(line)?;
                }
                joints[j].offset = DVec3::from_array(v);
            }
            "CHANNELS" => {
                let j = *stack
                    .last()
                    .ok_or_else(|| err(line, "CHANNELS outside a joint".into()))?;
                joints[j].first_channel = n_channels;
                let c = channels(tokens, line)?;
                n_channels += c.len();
                joints[j].channels.extend(c);
            }
            other => return Err(err(line, format!("unexpected '{other}' in the hierarchy"))),
        }
    }
    Ok(Hierarchy {
        joints,
        end_sites,
        channels: n_channels,
    })
}

/// A joint's CHANNELS after the keyword: their count (0 to 6), then their names.
fn channels(tokens: &mut Tokens, line: usize) -> Result<Vec<Channel>, TextError> {
    let n = tokens.number(line)?;
    if !(0.0..=6.0).contains(&n) || n.fract() != 0.0 {
        return Err(err(line, format!("CHANNELS count {n} (0 to 6 expected)")));
    }
    let mut out = Vec::with_capacity(n as usize);
    for _ in 0..n as usize {
        let (l2, c) = tokens
            .next()
            .ok_or_else(|| err(line, "missing channel name".into()))?;
        out.push(match c.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Pos(0),
            "yposition" => Channel::Pos(1),
            "zposition" => Channel::Pos(2),
            "xrotation" => Channel::Rot(0),
            "yrotation" => Channel::Rot(1),
            "zrotation" => Channel::Rot(2),
            _ => return Err(err(l2, format!("unknown channel '{c}'"))),
        });
    }
    Ok(out)
}

/// The MOTION header after its keyword: the frame count, the frame time (s) and the number of
/// values the frames need, each checked against what a file of `bytes` can describe.
fn motion_header(
    tokens: &mut Tokens,
    h: &Hierarchy,
    bytes: usize,
) -> Result<(usize, f64, usize), TextError> {
    let n_channels = h.channels;
    let expect = |tokens: &mut Tokens, word: &str| -> Result<usize, TextError> {
        let (l, t) = tokens
            .next()
            .ok_or_else(|| err(0, format!("missing '{word}'")))?;
        if t != word {
            return Err(err(l, format!("expected '{word}', found '{t}'")));
        }
        Ok(l)
    };
    let l = expect(&mut *tokens, "Frames:")?;
    let frames = tokens.number(l)?;
    if !(frames >= 0.0 && frames.fract() == 0.0) {
        return Err(err(l, format!("Frames: {frames} is not a count")));
    }
    let frames = frames as usize;
    // The motion data checks the frame count below, but only when there are channels; and the
    // joints × frames world transforms must not overflow or grow past what a trial can hold.
    if n_channels == 0 && frames > 0 {
        return Err(err(
            l,
            format!("Frames: {frames}, but the hierarchy has no channels: no motion to read"),
        ));
    }
    let needed = n_channels.checked_mul(frames).ok_or_else(|| {
        err(
            l,
            format!("Frames: {frames} with {n_channels} channels is more values than can exist"),
        )
    })?;
    let poses = h.joints.len().saturating_mul(frames);
    let allowed = bytes
        .saturating_mul(POSES_PER_BYTE)
        .saturating_add(POSE_SLACK)
        .min(MAX_JOINT_FRAMES);
    if poses > allowed {
        return Err(err(
            l,
            format!(
                "{} joints × {frames} frames is {poses} joint poses ({} MB), more than the {} \
                 bytes of the file can describe (at most {allowed} joint poses)",
                h.joints.len(),
                poses.saturating_mul(120) / 1_000_000,
                bytes
            ),
        ));
    }
    let l = expect(&mut *tokens, "Frame")?;
    let _ = expect(&mut *tokens, "Time:")?;
    let dt = tokens.number(l)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(err(l, format!("Frame Time {dt} is not a positive number")));
    }
    Ok((frames, dt, needed))
}

/// Forward kinematics in file units: every joint's world transform, frame-major.
fn forward_kinematics(
    joints: &[Joint],
    values: &[f64],
    n_channels: usize,
    frames: usize,
) -> Vec<DAffine3> {
    let mut world = Vec::with_capacity(joints.len() * frames);
    for f in 0..frames {
        let row = &values[f * n_channels..(f + 1) * n_channels];
        let base = world.len();
        for j in joints {
            let mut pos = j.offset;
            let mut rot = DMat3::IDENTITY;
            for (k, ch) in j.channels.iter().enumerate() {
                let v = row[j.first_channel + k];
                match *ch {
                    Channel::Pos(a) => pos[a] += v,
                    Channel::Rot(a) => {
                        let r = v.to_radians();
                        rot *= match a {
                            0 => DMat3::from_rotation_x(r),
                            1 => DMat3::from_rotation_y(r),
                            _ => DMat3::from_rotation_z(r),
                        };
                    }
                }
            }
            let local = DAffine3::from_mat3_translation(rot, pos);
            let w = match j.parent {
                Some(p) => world[base + p] * local,
                None => local,
            };
            world.push(w);
        }
    }
    world
}

/// The unit of the file from its rest-pose stature: the stature in file units, and the unit
/// (name, metres per file unit) that makes it nearest 1.7 m.
fn unit_of_rest_pose(joints: &[Joint]) -> (f64, &'static str, f64) {
    let mut rest = vec![DVec3::ZERO; joints.len()];
    for (i, j) in joints.iter().enumerate() {
        rest[i] = j.parent.map_or(DVec3::ZERO, |p| rest[p]) + j.offset;
    }
    let (lo, hi) = rest
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y), b.max(p.y))
        });
    let stature = (hi - lo).max(1e-9);
    let (unit_name, unit) = UNITS
        .iter()
        .copied()
        .min_by(|a, b| {
            let ea = (stature * a.1 / 1.7).ln().abs();
            let eb = (stature * b.1 / 1.7).ln().abs();
            ea.total_cmp(&eb)
        })
        .unwrap_or(UNITS[0]);
    (stature, unit_name, unit)
}

/// The trial of a hierarchy and its world transforms (file units): joint centres as markers in
/// metres, a leading pose of its own dropped, the skeleton kept.
fn trial_of(h: Hierarchy, mut world: Vec<DAffine3>, frames: usize, dt: f64) -> Trial {
    let Hierarchy {
        joints, end_sites, ..
    } = h;
    let nj = joints.len();
    let (stature, unit_name, unit) = unit_of_rest_pose(&joints);
    let mut trial = Trial::empty(Format::Bvh);
    trial.warnings.push(format!(
        "BVH has no unit field: rest-pose stature is {stature:.3} file units, read as {unit_name} ({unit} m per unit, {:.2} m)",
        stature * unit
    ));
    for w in &mut world {
        w.translation *= unit;
    }
    let mut frames = frames;
    let mut first_frame_time_s = 0.0;
    if let Some(jump) = leading_pose(&world, nj, frames) {
        trial.warnings.push(format!(
            "frame 0 is a pose of its own (a T-pose or calibration pose, as CMU conversions begin \
             with): its joints jump up to {:.2} m into frame 1, {:.0} times the largest move \
             between any two later frames; frame 0 is dropped, the motion starts at frame 1 \
             (t = {dt} s)",
            jump.jump_m, jump.ratio
        ));
        world.drain(..nj);
        frames -= 1;
        first_frame_time_s = dt;
    }
    let labels: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
    let mut markers = Markers::new(labels, frames);
    for f in 0..frames {
        for j in 0..nj {
            markers.set(f, j, world[f * nj + j].translation);
        }
    }
    trial.point_rate_hz = crate::io::snap_rate_hz(1.0 / dt);
    trial.first_frame_time_s = first_frame_time_s;
    trial.vertical_axis = Axis::Y;
    trial.markers = markers;
    trial.skeleton = Some(Skeleton {
        joints: joints
            .iter()
            .map(|j| SkeletonJoint {
                name: j.name.clone(),
                parent: j.parent,
                offset_m: j.offset * unit,
            })
            .collect(),
        world_from_joint: world,
        end_sites,
    });
    trial
}

/// A leading pose jumps into frame 1 by more than this many times the largest frame-to-frame
/// move of any joint over the rest of the clip. Chosen from the mechanics, not fitted: a
/// motion's largest move between two frames is its fastest joint's, and a captured first frame
/// continues the motion (a ratio near 1); CMU's T-pose frame turns the whole body into the
/// first pose of the take at once (0.6–1 m at 120 Hz).
pub const LEADING_POSE_RATIO: f64 = 3.0;
/// ... and by at least this much (a still clip's tiny moves make any ratio large).
pub const LEADING_POSE_MIN_JUMP_M: f64 = 0.1;

/// How far frame 0's joints jump into frame 1.
struct LeadingPose {
    jump_m: f64,
    ratio: f64,
}

/// Frame 0 when it is a pose of its own, not the start of the motion: see
/// [`LEADING_POSE_RATIO`]. Needs three frames or more.
fn leading_pose(world: &[DAffine3], joints: usize, frames: usize) -> Option<LeadingPose> {
    if frames < 3 || joints == 0 {
        return None;
    }
    let step = |f: usize| {
        (0..joints)
            .map(|j| {
                (world[(f + 1) * joints + j].translation - world[f * joints + j].translation)
                    .length()
            })
            .fold(0.0, f64::max)
    };
    let jump_m = step(0);
    let later = (1..frames - 1).map(step).fold(0.0, f64::max);
    let ratio = jump_m / later.max(1e-12);
    (jump_m > LEADING_POSE_MIN_JUMP_M && ratio > LEADING_POSE_RATIO)
        .then_some(LeadingPose { jump_m, ratio })
}

/// Whitespace tokens with their 1-based line numbers.
struct Tokens<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: Option<(usize, std::str::SplitWhitespace<'a>)>,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Tokens {
            lines: text.lines().enumerate(),
            current: None,
        }
    }
    fn next(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some((l, it)) = self.current.as_mut() {
                if let Some(t) = it.next() {
                    return Some((*l, t));
                }
            }
            let (i, line) = self.lines.next()?;
            self.current = Some((i + 1, line.split_whitespace()));
        }
    }
    fn number(&mut self, line: usize) -> Result<f64, TextError> {
        let (l, t) = self.next().ok_or_else(|| TextError {
            line,
            why: "a number is missing".into(),
        })?;
        t.parse().map_err(|_| TextError {
            line: l,
            why: format!("'{t}' is not a number"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-leg rig in centimetres (a 170 cm span) whose root moves 1 cm a frame; frame 0
    /// set to `first` (root X, and the knee's rotation in degrees).
    fn clip(first: (f64, f64), frames: usize) -> String {
        let mut s = String::from(
            "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
             Zrotation Yrotation Xrotation\n JOINT Knee\n {\n  OFFSET 0 -45 0\n  CHANNELS 3 \
             Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET 0 -45 0\n  }\n }\n \
             JOINT Head\n {\n  OFFSET 0 80 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n }\n}\n",
        );
        s += &format!("MOTION\nFrames: {frames}\nFrame Time: 0.01\n");
        for f in 0..frames {
            let (x, knee) = if f == 0 { first } else { (f as f64, 0.0) };
            s += &format!("{x} 90 0 0 0 0 {knee} 0 0 0 0 0\n");
        }
        s
    }

    /// A first frame far from the second (a T-pose) is dropped and said; a first frame that
    /// continues the motion is kept.
    #[test]
    fn a_leading_pose_is_dropped() {
        let t = read(&clip((0.0, 0.0), 50)).unwrap();
        assert_eq!(t.frames(), 50);
        assert_eq!(t.first_frame_time_s, 0.0);
        assert!(!t
            .warnings
            .iter()
            .any(|w| w.starts_with("frame 0 is a pose")));
        // Frame 0 with the leg raised 90°: the foot jumps 64 cm into frame 1.
        let t = read(&clip((1.0, 90.0), 50)).unwrap();
        assert_eq!(t.frames(), 49);
        assert_eq!(t.first_frame_time_s, 0.01);
        assert_eq!(t.skeleton.as_ref().unwrap().frames(), 49);
        let w = t
            .warnings
            .iter()
            .find(|w| w.starts_with("frame 0 is a pose"))
            .unwrap();
        assert!(w.contains("0.64 m"), "{w}");
        // The root at frame 1 is the file's frame 1 (x = 1 cm).
        assert!((t.markers.at(0, 0).x - 0.01).abs() < 1e-12);
        // Two frames: nothing to compare the jump with, kept.
        assert_eq!(read(&clip((1.0, 90.0), 2)).unwrap().frames(), 2);
    }
}
