//! The in-memory trial: one model for every reader.
//!
//! Everything is SI inside: positions in metres, forces in newtons, moments in newton-metres,
//! times in seconds on the file's own clock. Missing marker samples are NaN (readers turn a
//! negative C3D residual and an exact (0, 0, 0) into NaN). Force plates keep their geometry and
//! raw channels; [`crate::io::forceplate`] turns them into lab-frame reactions.

pub mod summary;

use glam::DVec3;
use serde::Serialize;

/// Which file format a trial came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    C3d,
    Trc,
    Mot,
    Sto,
    Bvh,
    Gltf,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::C3d => "c3d",
            Format::Trc => "trc",
            Format::Mot => "mot",
            Format::Sto => "sto",
            Format::Bvh => "bvh",
            Format::Gltf => "gltf",
        }
    }
}

/// A lab axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// Left, right, or neither (C3D EVENT:CONTEXTS).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, Hash)]
pub enum Side {
    Left,
    Right,
    General,
}

impl Side {
    pub fn parse(s: &str) -> Side {
        let t = s.trim().to_ascii_lowercase();
        if t.starts_with('l') {
            Side::Left
        } else if t.starts_with('r') {
            Side::Right
        } else {
            Side::General
        }
    }
}

/// Marker trajectories, frame-major: `positions_m[frame * count + marker]`.
#[derive(Clone, Debug, Default)]
pub struct Markers {
    pub labels: Vec<String>,
    pub frames: usize,
    pub positions_m: Vec<DVec3>,
}

impl Markers {
    pub fn new(labels: Vec<String>, frames: usize) -> Markers {
        let n = labels.len() * frames;
        Markers {
            labels,
            frames,
            positions_m: vec![DVec3::NAN; n],
        }
    }
    pub fn count(&self) -> usize {
        self.labels.len()
    }
    /// Index of the marker with this label: an exact match first, then one ignoring case and
    /// any `SUBJECT:` prefix that Vicon adds. Only a marker with at least one valid sample
    /// counts (a label that holds nothing is absent); among repeated labels, the first that
    /// holds data.
    pub fn find(&self, label: &str) -> Option<usize> {
        let has_data = |i: &usize| self.has_data(*i);
        if let Some(i) = (0..self.labels.len())
            .filter(|&i| self.labels[i] == label)
            .find(has_data)
        {
            return Some(i);
        }
        let want = label.rsplit(':').next().unwrap_or(label).trim();
        (0..self.labels.len())
            .filter(|&i| {
                let l = &self.labels[i];
                l.rsplit(':')
                    .next()
                    .unwrap_or(l)
                    .trim()
                    .eq_ignore_ascii_case(want)
            })
            .find(has_data)
    }
    /// Whether a marker has at least one valid (finite) sample.
    pub fn has_data(&self, marker: usize) -> bool {
        let n = self.labels.len();
        marker < n
            && self.positions_m[marker..]
                .iter()
                .step_by(n)
                .any(|p| p.is_finite())
    }
    pub fn at(&self, frame: usize, marker: usize) -> DVec3 {
        self.positions_m[frame * self.labels.len() + marker]
    }
    pub fn set(&mut self, frame: usize, marker: usize, p: DVec3) {
        let n = self.labels.len();
        self.positions_m[frame * n + marker] = p;
    }
    /// The trajectory of one marker.
    pub fn trajectory(&self, marker: usize) -> Vec<DVec3> {
        (0..self.frames).map(|f| self.at(f, marker)).collect()
    }
    /// Share of samples that are missing (NaN), 0 when there are none.
    pub fn missing_fraction(&self) -> f64 {
        if self.positions_m.is_empty() {
            return 0.0;
        }
        let missing = self.positions_m.iter().filter(|p| p.is_nan()).count();
        missing as f64 / self.positions_m.len() as f64
    }
}

/// Analog channels with scale and offset applied: `samples[channel][i]`.
#[derive(Clone, Debug, Default)]
pub struct Analog {
    pub rate_hz: f64,
    pub labels: Vec<String>,
    pub units: Vec<String>,
    pub samples: Vec<Vec<f64>>,
    /// Per channel, the scaled values of the converter's lowest and highest count, `[low, high]`
    /// (from ANALOG:BITS, FORMAT, OFFSET, SCALE and GEN_SCALE), where the file says its bits;
    /// empty or `None` where it does not. A channel at one of them is saturated.
    pub rails: Vec<Option<[f64; 2]>>,
}

impl Analog {
    pub fn len(&self) -> usize {
        self.samples.first().map_or(0, Vec::len)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A force platform as the C3D FORCE_PLATFORM group describes it.
#[derive(Clone, Debug)]
pub struct ForcePlate {
    /// 1, 2, 3 or 4 (others are skipped by the reader with a warning).
    pub plate_type: u16,
    /// The four corners in the lab, metres, in the C3D order (corner 1 is in the +x +y quadrant
    /// of the plate frame).
    pub corners_m: [DVec3; 4],
    /// FORCE_PLATFORM:ORIGIN in the plate frame, metres (types 1, 2, 4: from the plate's
    /// surface centre to the transducer origin; type 3: the sensor offsets a, b, az0).
    pub origin_m: DVec3,
    /// Zero-based analog channel indices (6 or 8).
    pub channels: Vec<usize>,
    /// Type 4: the 6×6 calibration matrix, row-major, applied to the channels.
    pub cal_matrix: Option<[[f64; 6]; 6]>,
    /// Factor that brings the moment channels to N·m (0.001 when the file stores N·mm).
    pub moment_to_nm: f64,
    /// Factor that brings the type 1 COP channels to metres.
    pub length_to_m: f64,
    /// FORCE_PLATFORM:ZERO, the analog frames (1-based, inclusive) of the baseline.
    pub zero_frames: Option<(usize, usize)>,
}

/// A ground reaction series in the lab frame, at its own rate: from a force plate, or one
/// foot's columns of an OpenSim .mot file.
#[derive(Clone, Debug)]
pub struct GroundReaction {
    /// `fp1`, `fp2` … for plates; the column prefix (`ground_force`, `1_ground_force`) for .mot.
    pub name: String,
    /// The foot this series belongs to when the file says so.
    pub side: Option<Side>,
    pub rate_hz: f64,
    pub first_time_s: f64,
    pub force_n: Vec<DVec3>,
    /// Centre of pressure; NaN where the vertical force is below the threshold.
    pub cop_m: Vec<DVec3>,
    /// Free moment about the vertical axis at the COP (NaN where the COP is undefined).
    pub free_moment_nm: Vec<f64>,
}

impl GroundReaction {
    pub fn len(&self) -> usize {
        self.force_n.len()
    }
    pub fn is_empty(&self) -> bool {
        self.force_n.is_empty()
    }
    pub fn time_s(&self, i: usize) -> f64 {
        self.first_time_s + i as f64 / self.rate_hz
    }
    /// Refuses the series: every value becomes not a number (what [`GroundReaction::refused`]
    /// tells).
    pub fn refuse(&mut self) {
        self.force_n.fill(DVec3::NAN);
        self.cop_m.fill(DVec3::NAN);
        self.free_moment_nm.fill(f64::NAN);
    }
    /// Refused by the reader's checks (`io::forceplate`): every value is not a number.
    pub fn refused(&self) -> bool {
        !self.is_empty() && self.force_n.iter().all(|f| f.is_nan())
    }
}

/// A labelled event (C3D EVENT group, or a session's hand labels).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Event {
    pub label: String,
    pub context: Side,
    pub time_s: f64,
    /// Zero-based index of the nearest stored point frame (may fall outside the stored range).
    pub frame: i64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    Male,
    Female,
}

/// Subject metadata, each field `None` when the file does not say.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Subject {
    pub mass_kg: Option<f64>,
    pub height_m: Option<f64>,
    pub sex: Option<Sex>,
    /// Knee width (across the femoral epicondyles), m, as a lab measures it for Plug-in Gait
    /// (`PROCESSING:RKneeWidth`/`LKneeWidth`, averaged).
    pub knee_width_m: Option<f64>,
    /// Ankle width (across the malleoli), m (`PROCESSING:RAnkleWidth`/`LAnkleWidth`).
    pub ankle_width_m: Option<f64>,
    /// Marker diameter, m (`PROCESSING:MarkerDiameter`, `SEG:MARKER_DIAMETER`).
    pub marker_diameter_m: Option<f64>,
}

/// A joint of a skeletal animation (BVH, glTF).
#[derive(Clone, Debug)]
pub struct SkeletonJoint {
    pub name: String,
    pub parent: Option<usize>,
    /// Offset from the parent joint in the parent's frame, metres.
    pub offset_m: DVec3,
}

/// Skeletal animation: hierarchy and per-frame world transforms of every joint.
#[derive(Clone, Debug, Default)]
pub struct Skeleton {
    pub joints: Vec<SkeletonJoint>,
    /// `world_from_joint[frame * joints + j]`, rigid transforms in metres.
    pub world_from_joint: Vec<glam::DAffine3>,
    /// Names of end sites (BVH `End Site`), kept as extra joints with a parent.
    pub end_sites: Vec<usize>,
}

impl Skeleton {
    pub fn frames(&self) -> usize {
        if self.joints.is_empty() {
            0
        } else {
            self.world_from_joint.len() / self.joints.len()
        }
    }
    /// Joints that are not BVH end sites.
    pub fn joint_count(&self) -> usize {
        self.joints.len() - self.end_sites.len()
    }
    pub fn world(&self, frame: usize, joint: usize) -> glam::DAffine3 {
        self.world_from_joint[frame * self.joints.len() + joint]
    }
}

/// One trial, whatever file it came from.
#[derive(Clone, Debug)]
pub struct Trial {
    pub format: Format,
    pub point_rate_hz: f64,
    /// Time of the first stored frame on the file's own clock.
    pub first_frame_time_s: f64,
    pub vertical_axis: Axis,
    pub markers: Markers,
    pub analog: Option<Analog>,
    pub force_plates: Vec<ForcePlate>,
    /// Lab-frame ground reactions (computed from plates, or read from a .mot).
    pub ground_reactions: Vec<GroundReaction>,
    pub events: Vec<Event>,
    pub subject: Subject,
    pub skeleton: Option<Skeleton>,
    /// Things the reader accepted but the user should know (skipped plates, repaired counts).
    pub warnings: Vec<String>,
    /// The file the trial was read from (`None` for the embedded sample and made-up trials).
    pub path: Option<std::path::PathBuf>,
    /// The separate file its ground reactions and plates were read from (`NAME_grf.mot` beside
    /// a marker file, or `--grf`: [`crate::io::open_capture`]); `None` when they are the file's
    /// own or there are none.
    pub ground_reactions_file: Option<std::path::PathBuf>,
}

impl Trial {
    /// The same motion with no force plates and no ground reactions: judged by what the
    /// motion alone says (`analyze --plates ignore`, the window's "ignore the plates").
    pub fn without_plates(mut self) -> Trial {
        self.force_plates.clear();
        self.ground_reactions.clear();
        self.ground_reactions_file = None;
        self
    }
    pub fn empty(format: Format) -> Trial {
        Trial {
            format,
            point_rate_hz: 0.0,
            first_frame_time_s: 0.0,
            vertical_axis: Axis::Z,
            markers: Markers::default(),
            analog: None,
            force_plates: Vec::new(),
            ground_reactions: Vec::new(),
            events: Vec::new(),
            subject: Subject::default(),
            skeleton: None,
            warnings: Vec::new(),
            path: None,
            ground_reactions_file: None,
        }
    }
    pub fn frames(&self) -> usize {
        self.markers.frames
    }
    pub fn frame_time_s(&self, frame: usize) -> f64 {
        self.first_frame_time_s + frame as f64 / self.point_rate_hz
    }
    /// The frame index (zero-based, possibly out of range) nearest to a time on the file's clock.
    pub fn frame_at(&self, time_s: f64) -> i64 {
        ((time_s - self.first_frame_time_s) * self.point_rate_hz).round() as i64
    }
}

/// Applies `NAME=left|right` plate assignments to a capture's ground reactions.
pub fn assign_plates(t: &mut Trial, specs: &[String]) -> Result<(), String> {
    if specs.is_empty() {
        return Ok(());
    }
    if t.ground_reactions.is_empty() {
        return Err("--plate: this trial has no force plates or ground reactions".into());
    }
    for spec in specs {
        let (name, side) = spec
            .split_once('=')
            .ok_or_else(|| format!("--plate {spec}: expected NAME=left or NAME=right"))?;
        let side = match side.trim() {
            "left" | "l" => Side::Left,
            "right" | "r" => Side::Right,
            other => return Err(format!("--plate {spec}: '{other}' is not left or right")),
        };
        let names: Vec<String> = t.ground_reactions.iter().map(|g| g.name.clone()).collect();
        let g = t
            .ground_reactions
            .iter_mut()
            .find(|g| g.name == name.trim())
            .ok_or_else(|| {
                format!(
                    "--plate {spec}: no series '{name}' (this trial has {})",
                    names.join(", ")
                )
            })?;
        g.side = Some(side);
    }
    Ok(())
}
