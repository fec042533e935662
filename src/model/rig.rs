//! Skeletal rigs (BVH, glTF): the joints of a skeleton read as anatomical roles, so that an
//! animation gets the same model as a marker trial (its joint centres are the trial's virtual
//! markers, named after the joints).
//!
//! Two readings, each said in the notes for every role ("by name", "by topology", or both):
//! - **name grammar** (`assets/landmarks.json`, `joints`): a joint name, after any prefix up to
//!   the last `:` (`mixamorig:`), is a side (`Left`/`Right` or `L`/`R` before the rest, the
//!   letter followed by a capital or a separator: `LHipJoint`, `l_foot`; or after it, as a word
//!   or after a separator: `Foot_L`, `thigh.l`) and a segment word (`UpLeg`, `Thigh`, `Hip`,
//!   `Femur` → hip; `Leg`, `Knee`, `Shin`, `Calf`, `Tibia` → knee; `Foot`, `Ankle` → ankle;
//!   `ToeBase`, `Toe`, `Toes` → toe; …). A joint is the centre of the segment it rotates:
//!   `LeftUpLeg` (the thigh) is the hip centre, `LeftLeg` the knee, `LeftFoot` the ankle.
//! - **topology** (the rest pose, from the offsets): from the root, down to the deepest joint
//!   from which two chains reach the floor (a root that only carries the body, such as an
//!   unmoving `Root` above `Hips`, is passed through); each chain is followed to its lowest end.
//!   Along a chain, the hip centre is where the thigh starts: the first segment that points
//!   mostly down (within about 45° of the vertical) and spans a fifth of the leg's height or
//!   more; a hip offset joint such as CMU's `LHipJoint` (from the pelvis centre out to the hip)
//!   is passed over, because its child is the joint that rotates the thigh. The knee ends the
//!   thigh, the ankle ends the next segment (the shank), the toe ends the one after (a toe
//!   joint, else the foot's end site: a rig with no toe joint). Which chain is left: the side
//!   of its names, else the rest pose (the left is up × forward, forward from ankle to toe).
//!
//! The toe centre is the toe joint's end site when it has one (the toe tip, on the sole: the
//! point the gait and contact checks follow), else the toe joint.
//!
//! The name wins where both readings give a joint; a disagreement is said. The arms, neck and
//! head are read by name only (`Arm`/`UpperArm`/`Shoulder`, `ForeArm`/`LowerArm`/`Elbow`,
//! `Hand`/`Wrist`, `Neck`, `Head` and its end site). The heel: a rig has no heel joint, so the
//! heel centre is the point straight below the ankle in the rest pose at the toe tip's height
//! (the sole under the ankle), carried by the ankle joint's frame ([`HeelPoint`]; BVH, whose
//! rest pose has every joint frame along the world's); where that cannot be made (glTF, or a
//! toe not below the ankle) it is the ankle itself. Either is said in the notes.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use glam::DVec3;
use serde::Deserialize;

use crate::model::landmarks::{
    Found, FoundLabel, Lack, LackKind, LegLacks, LegPart, Refusal, Resolution,
};
use crate::model::markerset::{CentreDef, MarkerSet};
use crate::trial::{Axis, Markers, Side, Skeleton};

const TABLE_JSON: &str = include_str!("../../assets/landmarks.json");

#[derive(Clone, Debug, Deserialize)]
struct GrammarRole {
    role: String,
    sided: bool,
    words: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct Grammar {
    roles: Vec<GrammarRole>,
}

#[derive(Clone, Debug, Deserialize)]
struct TableJson {
    joints: Grammar,
}

fn grammar() -> &'static Grammar {
    static G: OnceLock<Grammar> = OnceLock::new();
    // Checked by the test `the_grammar_parses`: a broken embedded table is a programming error.
    G.get_or_init(|| {
        serde_json::from_str::<TableJson>(TABLE_JSON)
            .expect("assets/landmarks.json has a valid 'joints' grammar")
            .joints
    })
}

/// How a role's joint was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum How {
    Name,
    Topology,
    Both,
}

impl How {
    fn words(self) -> &'static str {
        match self {
            How::Name => "by name",
            How::Topology => "by topology",
            How::Both => "by name and topology",
        }
    }
}

/// A joint name read as a side and a rest (normalised: lower case, no separators).
fn side_of(name: &str) -> (Side, String) {
    let bare = name.rsplit(':').next().unwrap_or(name).trim();
    let norm = |s: &str| -> String {
        s.chars()
            .filter(|c| !matches!(c, ' ' | '.' | '_' | '-' | '\t'))
            .flat_map(char::to_lowercase)
            .collect()
    };
    let lower = bare.to_lowercase();
    for (side, word, letter) in [(Side::Left, "left", 'l'), (Side::Right, "right", 'r')] {
        if let Some(rest) = lower.strip_prefix(word) {
            return (side, norm(rest));
        }
        if let Some(rest) = lower.strip_suffix(word) {
            if !rest.is_empty() {
                return (side, norm(rest));
            }
        }
        let chars: Vec<char> = bare.chars().collect();
        if chars.len() >= 3 && chars[0].to_ascii_lowercase() == letter {
            let next = chars[1];
            if next.is_uppercase() || matches!(next, '_' | '.' | '-' | ' ') {
                return (side, norm(&bare[1..]));
            }
        }
        if chars.len() >= 3 {
            let last = chars[chars.len() - 1].to_ascii_lowercase();
            let before = chars[chars.len() - 2];
            if last == letter && matches!(before, '_' | '.' | '-' | ' ') {
                return (side, norm(&bare[..bare.len() - 1]));
            }
        }
    }
    (Side::General, norm(bare))
}

/// The role a joint name plays by the grammar, with its word's rank (lower is preferred).
pub fn role_by_name(name: &str) -> Option<(String, Side, usize)> {
    let (side, rest) = side_of(name);
    for r in &grammar().roles {
        if r.sided != (side != Side::General) {
            continue;
        }
        if let Some(rank) = r.words.iter().position(|w| *w == rest) {
            return Some((r.role.clone(), side, rank));
        }
    }
    None
}

/// Rest-pose positions of every joint (offsets accumulated from the root).
fn rest_positions(sk: &Skeleton) -> Vec<DVec3> {
    let mut rest = vec![DVec3::ZERO; sk.joints.len()];
    for (i, j) in sk.joints.iter().enumerate() {
        // Parents come before their children (BVH and our glTF reader order them so); a
        // parent after its child is read from the root.
        rest[i] = match j.parent {
            Some(p) if p < i => rest[p] + j.offset_m,
            _ => j.offset_m,
        };
    }
    rest
}

/// One leg found by topology: joint indices of the hip, knee, ankle and toe.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LegChain {
    pub hip: usize,
    pub knee: usize,
    pub ankle: usize,
    pub toe: usize,
}

/// The legs by topology: the pelvis joint and its two chains, left first; or why not.
pub fn legs_by_topology(sk: &Skeleton, vertical: Axis) -> Result<(usize, [LegChain; 2]), String> {
    let n = sk.joints.len();
    if n == 0 {
        return Err("the skeleton has no joints".into());
    }
    let up = {
        let mut u = DVec3::ZERO;
        u[vertical.index()] = 1.0;
        u
    };
    let rest = rest_positions(sk);
    let h: Vec<f64> = rest.iter().map(|p| p.dot(up)).collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, j) in sk.joints.iter().enumerate() {
        if let Some(p) = j.parent.filter(|&p| p < i) {
            children[p].push(i);
        }
    }
    // Lowest rest height in each joint's subtree (children come after parents).
    let mut low = h.clone();
    for i in (0..n).rev() {
        if let Some(p) = sk.joints[i].parent.filter(|&p| p < i) {
            low[p] = low[p].min(low[i]);
        }
    }
    let floor = low.iter().copied().fold(f64::INFINITY, f64::min);
    let top = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = top - floor;
    if !(span.is_finite() && span > 0.0) {
        return Err("the rest pose has no height".into());
    }
    let reaches = |c: usize| low[c] < floor + 0.1 * span;
    let roots: Vec<usize> = (0..n)
        .filter(|&i| sk.joints[i].parent.is_none_or(|p| p >= i))
        .collect();
    let mut at = match roots.as_slice() {
        [r] => *r,
        _ => return Err(format!("{} roots", roots.len())),
    };
    let pelvis = loop {
        let down: Vec<usize> = children[at]
            .iter()
            .copied()
            .filter(|&c| reaches(c))
            .collect();
        match down.len() {
            0 => {
                return Err(format!(
                    "no chain from {} reaches the floor",
                    sk.joints[at].name
                ))
            }
            1 => at = down[0],
            _ => break at,
        }
    };
    let mut down: Vec<usize> = children[pelvis]
        .iter()
        .copied()
        .filter(|&c| reaches(c))
        .collect();
    down.sort_by(|a, b| low[*a].total_cmp(&low[*b]));
    down.truncate(2);
    let mut legs = Vec::new();
    for &start in &down {
        // The chain: from the pelvis, always into the child that reaches lowest.
        let mut chain = vec![pelvis, start];
        let mut j = start;
        while let Some(&next) = children[j]
            .iter()
            .min_by(|a, b| low[**a].total_cmp(&low[**b]))
        {
            chain.push(next);
            j = next;
        }
        legs.push(chain_roles(sk, &rest, &h, &chain, h[pelvis] - floor)?);
    }
    let (a, b) = (legs[0].clone(), legs[1].clone());
    // Which is left: the names' side, else the rest pose.
    let name_side = |leg: &LegChain| {
        [leg.hip, leg.knee, leg.ankle, leg.toe]
            .iter()
            .map(|&j| side_of(&sk.joints[j].name).0)
            .find(|s| *s != Side::General)
    };
    let a_left = match (name_side(&a), name_side(&b)) {
        (Some(Side::Left), _) | (_, Some(Side::Right)) => true,
        (Some(Side::Right), _) | (_, Some(Side::Left)) => false,
        _ => {
            let fwd =
                ((rest[a.toe] - rest[a.ankle]) + (rest[b.toe] - rest[b.ankle])).reject_from(up);
            let left = up.cross(fwd);
            (rest[a.hip] - rest[b.hip]).dot(left) > 0.0
        }
    };
    Ok(if a_left {
        (pelvis, [a, b])
    } else {
        (pelvis, [b, a])
    })
}

/// Hip, knee, ankle and toe along one chain `[pelvis, …, lowest end]`.
fn chain_roles(
    sk: &Skeleton,
    rest: &[DVec3],
    h: &[f64],
    chain: &[usize],
    leg_height: f64,
) -> Result<LegChain, String> {
    // Segments between distinct points: a joint at its parent's place (a zero offset) is one
    // point with it, named by the deeper joint (the one that rotates what follows).
    let eps = 1e-4 * leg_height.max(1e-9);
    let mut points: Vec<usize> = vec![chain[0]];
    for &j in &chain[1..] {
        let last = *points.last().unwrap_or(&chain[0]);
        if (rest[j] - rest[last]).length() <= eps {
            if let Some(p) = points.last_mut() {
                *p = j;
            }
        } else {
            points.push(j);
        }
    }
    let name = |j: usize| sk.joints[j].name.clone();
    let thigh = (0..points.len().saturating_sub(1)).find(|&k| {
        let (a, b) = (points[k], points[k + 1]);
        let len = (rest[b] - rest[a]).length();
        let drop = h[a] - h[b];
        drop > 0.7 * len && drop > 0.2 * leg_height
    });
    let Some(k) = thigh else {
        return Err(format!(
            "the chain to {} has no thigh (a segment pointing down)",
            name(*chain.last().unwrap_or(&chain[0]))
        ));
    };
    if points.len() < k + 4 {
        return Err(format!(
            "the chain from {} has {} joints below the hip (knee, ankle and toe needed)",
            name(points[k]),
            points.len() - k - 1
        ));
    }
    let (hip, knee, ankle, toe) = (points[k], points[k + 1], points[k + 2], points[k + 3]);
    if h[knee] - h[ankle] <= 0.0 {
        return Err(format!(
            "below the knee {} the chain does not go down",
            name(knee)
        ));
    }
    Ok(LegChain {
        hip,
        knee,
        ankle,
        toe,
    })
}

/// By name: the best-ranked joint of each (role, side), among the joints that are not end sites
/// and that the markers carry.
fn joints_by_name(
    sk: &Skeleton,
    markers: &Markers,
    names: &[String],
) -> BTreeMap<(String, SideKey), (usize, usize)> {
    let mut by_name: BTreeMap<(String, SideKey), (usize, usize)> = BTreeMap::new();
    for (j, n) in names.iter().enumerate() {
        if sk.end_sites.contains(&j) || markers.find(n).is_none() {
            continue;
        }
        if let Some((role, side, rank)) = role_by_name(n) {
            let key = (role, SideKey::of(side));
            match by_name.get(&key) {
                Some(&(_, r)) if r <= rank => {}
                _ => {
                    by_name.insert(key, (j, rank));
                }
            }
        }
    }
    by_name
}

/// The note on the pelvis: the joint where the legs branch (and what the name grammar says), or
/// why the topology found no legs.
fn pelvis_note(
    topo: &Result<(usize, [LegChain; 2]), String>,
    named: Option<usize>,
    names: &[String],
) -> String {
    match topo {
        Ok((pelvis, _)) => {
            let how = match named {
                Some(j) if j == *pelvis => "by name and topology: where the legs branch".into(),
                Some(j) => format!(
                    "by topology, where the legs branch; the name grammar says {}",
                    names[j]
                ),
                None => "by topology: where the legs branch".to_string(),
            };
            format!("pelvis: joint {} ({how})", names[*pelvis])
        }
        Err(why) => format!("legs by topology: none ({why})"),
    }
}

/// A leg joint (`joint`: hip, knee, ankle, toe) from the joint its name gives and the one the
/// topology gives, with how it was found; the toe joint's end site, when it has one, is the toe
/// tip (on the sole).
fn pick_joint(
    sk: &Skeleton,
    names: &[String],
    rest: &[DVec3],
    joint: &str,
    named: Option<usize>,
    by_topo: Option<usize>,
) -> Option<(usize, String)> {
    let pick = match (named, by_topo) {
        (Some(a), Some(b)) if a == b || (rest[a] - rest[b]).length() < 1e-9 => {
            Some((a, How::Both.words().to_string()))
        }
        (Some(a), Some(b)) => Some((
            a,
            format!("{}; the topology says {}", How::Name.words(), names[b]),
        )),
        (Some(a), None) => Some((a, How::Name.words().to_string())),
        (None, Some(b)) => Some((
            b,
            if sk.end_sites.contains(&b) {
                format!(
                    "{}: the foot's end site, the rig has no toe joint",
                    How::Topology.words()
                )
            } else {
                How::Topology.words().to_string()
            },
        )),
        (None, None) => None,
    };
    pick.map(|(j, how)| match tip_of(sk, joint, j) {
        Some(t) => (t, format!("{} {how}; its end site, the toe tip", names[j])),
        None => (j, how),
    })
}

/// A marker set from a skeleton's joints (see the module documentation).
///
/// `rigid_heel`: the rest pose has every joint frame along the world's (BVH), so that a point
/// fixed below the ankle in the rest pose can be carried by the ankle joint's frame; otherwise
/// the heel centre is the ankle's.
pub fn resolve(
    sk: &Skeleton,
    markers: &Markers,
    vertical: Axis,
    rigid_heel: bool,
) -> Result<RigResolution, Refusal> {
    let names: Vec<String> = sk.joints.iter().map(|j| j.name.clone()).collect();
    let is_end = |j: usize| sk.end_sites.contains(&j);
    let by_name = joints_by_name(sk, markers, &names);
    let named = |role: &str, side: Side| {
        by_name
            .get(&(role.to_string(), SideKey::of(side)))
            .map(|&(j, _)| j)
    };
    let topo = legs_by_topology(sk, vertical);
    let mut missing = Vec::new();
    let mut legs = Vec::new();
    let mut b = Builder {
        names: &names,
        markers,
        notes: Vec::new(),
        centres: BTreeMap::new(),
        found: Found::default(),
    };
    let rest = rest_positions(sk);
    let up = vertical.unit();
    let mut heels = Vec::new();
    b.notes
        .push(pelvis_note(&topo, named("pelvis", Side::General), &names));
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let p = if side == Side::Left { "l" } else { "r" };
        let chain = topo.as_ref().ok().map(|(_, legs)| &legs[k]);
        let mut lacks = Vec::new();
        let mut picked: Vec<(&str, usize)> = Vec::new();
        for (joint, role, centre_role) in [
            ("hip", "hip", "hjc"),
            ("knee", "knee", "kjc"),
            ("ankle", "ankle", "ajc"),
            ("toe", "toe", "toe"),
        ] {
            let by_topo = chain.map(|c| match joint {
                "hip" => c.hip,
                "knee" => c.knee,
                "ankle" => c.ankle,
                _ => c.toe,
            });
            match pick_joint(sk, &names, &rest, joint, named(role, side), by_topo) {
                Some((j, how)) => {
                    b.record(&format!("{p}_{joint}"), centre_role, side, j, &how);
                    picked.push((joint, j));
                }
                None => lacks.push(joint),
            }
        }
        let at = |joint: &str| picked.iter().find(|(n, _)| *n == joint).map(|(_, j)| *j);
        if let (Some(ankle), Some(toe)) = (at("ankle"), at("toe")) {
            let drop_m = (rest[ankle] - rest[toe]).dot(up);
            let heel = (rigid_heel && drop_m > 0.0).then(|| HeelPoint {
                centre: format!("{p}_heel"),
                ankle,
                local_m: -up * drop_m,
            });
            b.heel(p, ankle, drop_m, heel.is_some());
            heels.extend(heel);
        }
        if !lacks.is_empty() {
            legs.push(leg_lacks(side, &lacks));
            missing.push(format!(
                "{} leg: {} (no joint by name or by topology)",
                if side == Side::Left { "left" } else { "right" },
                lacks.join(", ")
            ));
        }
        b.arm(p, side, &named);
    }
    b.neck_and_head(sk, &named);
    if !missing.is_empty() {
        if let Err(why) = &topo {
            missing.push(format!("the legs by topology: {why}"));
        }
        return Err(Refusal {
            pelvis: false,
            legs,
            missing,
            tried: names
                .into_iter()
                .enumerate()
                .filter(|(j, _)| !is_end(*j))
                .map(|(_, n)| n)
                .collect(),
            seen: Vec::new(),
        });
    }
    let mut requires: Vec<String> = b
        .centres
        .values()
        .flat_map(|d| match d {
            CentreDef::Mean { mean } => mean.clone(),
            _ => Vec::new(),
        })
        .collect();
    requires.sort();
    requires.dedup();
    Ok(RigResolution {
        resolution: Resolution {
            set: MarkerSet {
                name: SET_NAME.into(),
                description: "made from the skeleton's joints by name grammar and topology".into(),
                requires,
                pelvis: None,
                centres: b.centres,
                optional: Vec::new(),
            },
            notes: b.notes,
            found: b.found,
        },
        heels,
    })
}

/// The name of the marker sets made from a skeleton.
pub const SET_NAME: &str = "skeleton";

/// The joints a skeleton's leg lacks, typed (none is near: a joint is found by name or by
/// topology, or not).
fn leg_lacks(side: Side, joints: &[&str]) -> LegLacks {
    LegLacks {
        side,
        lacks: joints
            .iter()
            .map(|joint| Lack {
                part: match *joint {
                    "hip" => LegPart::Hip,
                    "knee" => LegPart::Knee,
                    "ankle" => LegPart::Ankle,
                    _ => LegPart::Toe,
                },
                kind: LackKind::Absent,
                text: format!("{joint} (no joint by name or by topology)"),
            })
            .collect(),
    }
}

/// A skeleton's set, and the heels placed in the ankle joints' frames.
#[derive(Clone, Debug)]
pub struct RigResolution {
    pub resolution: Resolution,
    pub heels: Vec<HeelPoint>,
}

/// A heel centre fixed in an ankle joint's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct HeelPoint {
    pub centre: String,
    pub ankle: usize,
    /// The point in the ankle joint's frame, metres.
    pub local_m: DVec3,
}

impl HeelPoint {
    /// The point's trajectory, from the skeleton's joint transforms.
    pub fn track(&self, sk: &Skeleton) -> Vec<DVec3> {
        (0..sk.frames())
            .map(|f| sk.world(f, self.ankle).transform_point3(self.local_m))
            .collect()
    }
}

/// The end site below a toe joint (its tip), when the joint is a toe and has one.
fn tip_of(sk: &Skeleton, joint: &str, j: usize) -> Option<usize> {
    if joint != "toe" || sk.end_sites.contains(&j) {
        return None;
    }
    sk.end_sites
        .iter()
        .copied()
        .find(|&e| sk.joints[e].parent == Some(j))
}

/// The centres, notes and roles being made.
struct Builder<'a> {
    names: &'a [String],
    markers: &'a Markers,
    notes: Vec<String>,
    centres: BTreeMap<String, CentreDef>,
    found: Found,
}

impl Builder<'_> {
    /// `centre` is joint `j`, playing `role` (a landmark role of `assets/landmarks.json`),
    /// found `how`.
    /// An arm, by name, when it is there: shoulder, elbow, wrist.
    fn arm(&mut self, p: &str, side: Side, named: &dyn Fn(&str, Side) -> Option<usize>) {
        let Some(s) = named("shoulder", side) else {
            return;
        };
        self.record(&format!("{p}_shoulder"), "shoulder", side, s, "by name");
        if let Some(e) = named("elbow", side) {
            self.record(&format!("{p}_elbow"), "elbow_lat", side, e, "by name");
            if let Some(w) = named("wrist", side) {
                self.record(&format!("{p}_wrist"), "wrist", side, w, "by name");
            }
        }
    }

    /// The neck and the head's top (its end site when it has one), by name.
    fn neck_and_head(&mut self, sk: &Skeleton, named: &dyn Fn(&str, Side) -> Option<usize>) {
        let Some(neck) = named("neck", Side::General) else {
            return;
        };
        self.record("neck", "c7", Side::General, neck, "by name");
        if let Some(head) = named("head", Side::General) {
            let top = (0..self.names.len())
                .find(|&j| sk.end_sites.contains(&j) && sk.joints[j].parent == Some(head))
                .unwrap_or(head);
            let how = if top == head {
                "by name"
            } else {
                "by name: the head joint's end site"
            };
            self.record("head_top", "head", Side::General, top, how);
        }
    }

    /// A rig's heel (`p`: the side's prefix): the ankle's centre, or (`rigid`) the point
    /// `drop_m` below the ankle in the rest pose carried by the ankle joint's frame.
    fn heel(&mut self, p: &str, ankle: usize, drop_m: f64, rigid: bool) {
        let label = self.names[ankle].clone();
        self.notes.push(if rigid {
            format!(
                "{p}_heel: a rig has no heel joint: the point {:.0} mm below the ankle {label} \
                 in the rest pose (at the toe tip's height: the sole), carried by the ankle \
                 joint's frame",
                drop_m * 1000.0
            )
        } else {
            format!(
                "{p}_heel: a rig has no heel joint: the heel centre is the ankle's ({label}); \
                 the foot runs ankle → toe"
            )
        });
        self.centres
            .insert(format!("{p}_heel"), CentreDef::Mean { mean: vec![label] });
    }

    fn record(&mut self, centre: &str, role: &str, side: Side, j: usize, how: &str) {
        let label = self.names[j].clone();
        self.notes.push(format!("{centre}: joint {label} ({how})"));
        self.centres.insert(
            centre.to_string(),
            CentreDef::Mean {
                mean: vec![label.clone()],
            },
        );
        if let Some(marker) = self.markers.find(&label) {
            if !self
                .found
                .labels
                .iter()
                .any(|f| f.label == label && f.role == role)
            {
                self.found.labels.push(FoundLabel {
                    label,
                    role: role.to_string(),
                    side,
                    rank: 0,
                    marker,
                    how: format!("joint {} ({how})", self.names[j]),
                });
            }
        }
    }
}

/// A side as a map key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum SideKey {
    Left,
    Right,
    Mid,
}

impl SideKey {
    fn of(s: Side) -> SideKey {
        match s {
            Side::Left => SideKey::Left,
            Side::Right => SideKey::Right,
            Side::General => SideKey::Mid,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::SkeletonJoint;

    #[test]
    fn the_grammar_parses() {
        assert!(grammar().roles.iter().any(|r| r.role == "knee"));
    }

    /// The rigs' spellings land on one role and side.
    #[test]
    fn names_of_the_rigs() {
        let r = |n: &str| role_by_name(n).map(|(role, side, _)| (role, side));
        let l = |s: &str| Some((s.to_string(), Side::Left));
        let rt = |s: &str| Some((s.to_string(), Side::Right));
        assert_eq!(r("LeftUpLeg"), l("hip"));
        assert_eq!(r("LeftLeg"), l("knee"));
        assert_eq!(r("LeftFoot"), l("ankle"));
        assert_eq!(r("LeftToeBase"), l("toe"));
        assert_eq!(r("mixamorig:RightToeBase"), rt("toe"));
        assert_eq!(r("thigh_l"), l("hip"));
        assert_eq!(r("calf.R"), rt("knee"));
        assert_eq!(r("l_foot"), l("ankle"));
        assert_eq!(r("RKnee"), rt("knee"));
        assert_eq!(r("RightHip"), rt("hip"));
        assert_eq!(r("Hips"), Some(("pelvis".to_string(), Side::General)));
        // A hip offset joint and a bare segment word are not legs' joints.
        assert_eq!(r("LHipJoint"), None);
        assert_eq!(r("Leg"), None);
        assert_eq!(r("LowerBack"), None);
    }

    /// A skeleton from (name, parent, offset) rows; end sites are rows whose name ends in
    /// `_End`.
    fn skeleton(rows: &[(&str, Option<usize>, [f64; 3])]) -> (Skeleton, Markers) {
        let joints: Vec<SkeletonJoint> = rows
            .iter()
            .map(|(n, p, o)| SkeletonJoint {
                name: n.to_string(),
                parent: *p,
                offset_m: DVec3::from_array(*o),
            })
            .collect();
        let end_sites = (0..rows.len())
            .filter(|&i| rows[i].0.ends_with("_End"))
            .collect();
        let sk = Skeleton {
            joints,
            world_from_joint: Vec::new(),
            end_sites,
        };
        let rest = rest_positions(&sk);
        let mut m = Markers::new(rows.iter().map(|r| r.0.to_string()).collect(), 2);
        for f in 0..2 {
            for (k, p) in rest.iter().enumerate() {
                m.set(f, k, *p);
            }
        }
        (sk, m)
    }

    /// A rig whose names say nothing (j0, j1, …) still gets its legs, by topology: an
    /// unmoving root above the pelvis, a hip offset joint on each side (at the pelvis centre,
    /// then out to the hip), legs splayed as CMU's rest pose has them, toes forward (+Z), a
    /// spine with arms; the left leg is +X (up × forward).
    #[test]
    fn meaningless_names_get_legs_by_topology() {
        let rows: Vec<(&str, Option<usize>, [f64; 3])> = vec![
            ("j0", None, [0.0, 0.0, 0.0]),         // unmoving root
            ("j1", Some(0), [0.0, 0.95, 0.0]),     // pelvis
            ("j2", Some(1), [0.0, 0.0, 0.0]),      // right hip offset joint
            ("j3", Some(2), [-0.09, -0.10, 0.03]), // right hip centre
            ("j4", Some(3), [-0.14, -0.39, 0.0]),  // right knee
            ("j5", Some(4), [-0.13, -0.37, 0.0]),  // right ankle
            ("j6", Some(5), [-0.01, -0.03, 0.12]), // right toe
            ("j6_End", Some(6), [0.0, 0.0, 0.06]),
            ("j7", Some(1), [0.0, 0.0, 0.0]), // left hip offset joint
            ("j8", Some(8), [0.09, -0.10, 0.03]),
            ("j9", Some(9), [0.14, -0.39, 0.0]),
            ("j10", Some(10), [0.13, -0.37, 0.0]),
            ("j11", Some(11), [0.01, -0.03, 0.12]),
            ("j11_End", Some(12), [0.0, 0.0, 0.06]),
            ("j12", Some(1), [0.0, 0.25, 0.0]),  // spine
            ("j13", Some(14), [0.0, 0.25, 0.0]), // chest
            ("j14", Some(15), [0.2, 0.0, 0.0]),  // an arm, hanging
            ("j15", Some(16), [0.0, -0.3, 0.0]),
            ("j15_End", Some(17), [0.0, -0.3, 0.0]),
            ("j16", Some(15), [0.0, 0.2, 0.0]), // head
            ("j16_End", Some(19), [0.0, 0.2, 0.0]),
        ];
        let (sk, m) = skeleton(&rows);
        let (pelvis, [left, right]) = legs_by_topology(&sk, Axis::Y).unwrap();
        assert_eq!(sk.joints[pelvis].name, "j1");
        let names =
            |c: &LegChain| [c.hip, c.knee, c.ankle, c.toe].map(|j| sk.joints[j].name.clone());
        assert_eq!(names(&left), ["j8", "j9", "j10", "j11"]);
        assert_eq!(names(&right), ["j3", "j4", "j5", "j6"]);
        let r = resolve(&sk, &m, Axis::Y, true).unwrap().resolution;
        assert_eq!(
            r.set.centres["l_knee"],
            CentreDef::Mean {
                mean: vec!["j9".into()]
            }
        );
        assert_eq!(
            r.set.centres["r_heel"],
            CentreDef::Mean {
                mean: vec!["j5".into()]
            }
        );
        assert!(
            r.notes.iter().any(|n| n == "l_hip: joint j8 (by topology)"),
            "{:?}",
            r.notes
        );
        assert!(r
            .notes
            .iter()
            .any(|n| n.starts_with("pelvis: joint j1 (by topology")));

        // The heel: 30 mm below the ankle (the toe tip's rest height), fixed in the ankle
        // joint's frame; carried by it when the foot turns (90° about X, moved to (1, 2, 3)).
        let rr = resolve(&sk, &m, Axis::Y, true).unwrap();
        let lh = rr.heels.iter().find(|h| h.centre == "l_heel").unwrap();
        assert_eq!(sk.joints[lh.ankle].name, "j10");
        assert!(
            (lh.local_m - DVec3::new(0.0, -0.03, 0.0)).length() < 1e-9,
            "{lh:?}"
        );
        let mut moved = sk.clone();
        moved.world_from_joint = vec![glam::DAffine3::IDENTITY; sk.joints.len()];
        moved.world_from_joint[lh.ankle] = glam::DAffine3::from_rotation_translation(
            glam::DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
            DVec3::new(1.0, 2.0, 3.0),
        );
        let track = lh.track(&moved);
        assert!(
            (track[0] - DVec3::new(1.0, 2.0, 2.97)).length() < 1e-9,
            "{track:?}"
        );
        assert!(resolve(&sk, &m, Axis::Y, false).unwrap().heels.is_empty());

        // Mirrored (the left leg listed first and toes towards −Z): still left by the pose.
        let mirrored: Vec<(&str, Option<usize>, [f64; 3])> = rows
            .iter()
            .map(|(n, p, o)| (*n, *p, [o[0], o[1], -o[2]]))
            .collect();
        let (sk, _) = skeleton(&mirrored);
        let (_, [left, _]) = legs_by_topology(&sk, Axis::Y).unwrap();
        assert_eq!(sk.joints[left.hip].name, "j3");
    }

    /// A rig with no toe joint takes the foot's end site as the toe; one with a leg cut at the
    /// knee is refused with what is missing.
    #[test]
    fn no_toe_joint_and_a_cut_leg() {
        let rows: Vec<(&str, Option<usize>, [f64; 3])> = vec![
            ("Hips", None, [0.0, 90.0, 0.0]),
            ("LeftHip", Some(0), [11.0, 0.0, 0.0]),
            ("LeftKnee", Some(1), [0.0, -44.0, 0.0]),
            ("LeftAnkle", Some(2), [0.0, -44.0, 0.0]),
            ("LeftAnkle_End", Some(3), [0.0, -4.7, 15.9]),
            ("RightHip", Some(0), [-11.0, 0.0, 0.0]),
            ("RightKnee", Some(5), [0.0, -44.0, 0.0]),
            ("RightAnkle", Some(6), [0.0, -44.0, 0.0]),
            ("RightAnkle_End", Some(7), [0.0, -4.7, 15.9]),
            ("Chest", Some(0), [0.0, 30.0, 0.0]),
        ];
        let (sk, m) = skeleton(&rows);
        let r = resolve(&sk, &m, Axis::Y, true).unwrap().resolution;
        assert_eq!(
            r.set.centres["l_toe"],
            CentreDef::Mean {
                mean: vec!["LeftAnkle_End".into()]
            }
        );
        assert!(r
            .notes
            .iter()
            .any(|n| n.starts_with("l_knee: joint LeftKnee (by name and topology")));
        let cut = &rows[..3];
        let (sk, m) = skeleton(cut);
        let e = resolve(&sk, &m, Axis::Y, true).unwrap_err();
        assert!(e.to_string().contains("right leg"), "{e}");
    }
}
