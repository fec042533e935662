//! OpenSim model files (`.osim`, format 4.x and 3.x): what locoproof takes from a scaled model —
//! the bodies' masses, the joints' centres in their parent bodies, and the placed markers. The
//! joint centres of a scaled and marker-placed model can replace the set's regressed hip
//! centres (see [`crate::model::markerset::adopt_model_centres`]).
//!
//! Read: `BodySet` bodies (`mass`, `mass_center`); joints (4.x: under `JointSet`, parent frame
//! by `socket_parent_frame` → a `PhysicalOffsetFrame` with `socket_parent` and `translation`;
//! 3.x: nested in the child body with `parent_body` and `location_in_parent`); `MarkerSet`
//! markers (`socket_parent_frame` or `body`, and `location`). A joint whose `SpatialTransform`
//! translates with a coordinate (a knee following its angle) has no fixed centre and is marked
//! so.

use glam::DVec3;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum OsimError {
    #[error("not an OpenSim model: {0}")]
    Xml(String),
    #[error("OpenSim model: {what} '{name}': {why}")]
    Bad {
        what: &'static str,
        name: String,
        why: String,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct OsimBody {
    pub name: String,
    pub mass_kg: f64,
    pub mass_center_m: DVec3,
    /// Principal moments about the centre of mass in the body's frame, [Ixx, Iyy, Izz] (the
    /// products of inertia are not kept: OpenSim's leg bodies have none).
    pub inertia_kg_m2: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct OsimJoint {
    pub name: String,
    pub parent_body: String,
    pub child_body: String,
    /// The joint's origin in the parent body's frame.
    pub centre_in_parent_m: DVec3,
    /// The joint's origin in the child body's frame (where the child hangs when the joint's
    /// coordinates are zero).
    pub centre_in_child_m: DVec3,
    /// False when a translation of the joint follows a coordinate (the centre moves).
    pub fixed_centre: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct OsimMarker {
    pub name: String,
    pub body: String,
    pub location_m: DVec3,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct OsimModel {
    pub name: String,
    pub bodies: Vec<OsimBody>,
    pub joints: Vec<OsimJoint>,
    pub markers: Vec<OsimMarker>,
}

impl OsimModel {
    /// The sum of the bodies' masses (a scaled model's: the subject's mass).
    pub fn mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }
    pub fn joint(&self, name: &str) -> Option<&OsimJoint> {
        self.joints.iter().find(|j| j.name == name)
    }
    /// A leg's joint, `hip` (pelvis → thigh) or `knee` (thigh → shank), on side `r` or `l`: by the
    /// usual names (`hip_r`, `r_hip`, `knee_R`), else by the chain, whatever the names
    /// (Rajagopal 2016's knee is `walker_knee_r`): the hip is the joint from the pelvis (the body
    /// the ground joint carries) to a body of that side that carries another, the knee the one
    /// joint from the hip's child to a body that carries another (a patella carries nothing).
    pub fn leg_joint(&self, joint: &str, side: &str) -> Option<&OsimJoint> {
        let named = [
            format!("{joint}_{side}"),
            format!("{side}_{joint}"),
            format!("{joint}_{}", side.to_uppercase()),
        ];
        if let Some(j) = named.iter().find_map(|n| self.joint(n)) {
            return Some(j);
        }
        let side = side.to_ascii_lowercase();
        let sided = |body: &str| {
            let b = body.to_ascii_lowercase();
            b.ends_with(&format!("_{side}")) || b.starts_with(&format!("{side}_"))
        };
        let carries = |body: &str| self.joints.iter().any(|j| j.parent_body == body);
        fn only<'a>(mut it: impl Iterator<Item = &'a OsimJoint>) -> Option<&'a OsimJoint> {
            let first = it.next()?;
            it.next().is_none().then_some(first)
        }
        match joint {
            "hip" => {
                let pelvis = &self
                    .joints
                    .iter()
                    .find(|j| j.parent_body == "ground")?
                    .child_body;
                only(self.joints.iter().filter(|j| {
                    &j.parent_body == pelvis && sided(&j.child_body) && carries(&j.child_body)
                }))
            }
            "knee" => {
                let thigh = &self.leg_joint("hip", &side)?.child_body;
                only(
                    self.joints
                        .iter()
                        .filter(|j| &j.parent_body == thigh && carries(&j.child_body)),
                )
            }
            _ => None,
        }
    }
    /// The model's markers on a body.
    pub fn markers_on<'a>(&'a self, body: &'a str) -> impl Iterator<Item = &'a OsimMarker> {
        self.markers.iter().filter(move |m| m.body == body)
    }
}

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

fn text<'a>(n: Node<'a, '_>, tag: &str) -> Option<&'a str> {
    child(n, tag).and_then(|c| c.text()).map(str::trim)
}

fn vec3(what: &'static str, name: &str, s: Option<&str>) -> Result<DVec3, OsimError> {
    let bad = |why: String| OsimError::Bad {
        what,
        name: name.to_string(),
        why,
    };
    let s = s.ok_or_else(|| bad("no vector".into()))?;
    let v: Vec<f64> = s
        .split_whitespace()
        .map(|x| {
            x.parse::<f64>()
                .map_err(|_| bad(format!("'{x}' is not a number")))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(bad(format!("'{s}' is not three finite numbers")));
    }
    Ok(DVec3::new(v[0], v[1], v[2]))
}

/// The last component of a socket path (`/bodyset/pelvis`, `../pelvis`, `pelvis`).
fn leaf(path: &str) -> &str {
    path.trim().rsplit('/').next().unwrap_or("")
}

/// Whether a joint's spatial transform translates the child with a coordinate or a non-zero
/// constant.
fn translates(joint: Node) -> bool {
    let Some(st) = child(joint, "SpatialTransform") else {
        return false;
    };
    st.children()
        .filter(|c| {
            c.has_tag_name("TransformAxis")
                && c.attribute("name")
                    .is_some_and(|n| n.starts_with("translation"))
        })
        .any(|ax| {
            let coords = text(ax, "coordinates").unwrap_or("");
            if !coords.is_empty() {
                return true;
            }
            // A constant (possibly under a multiplier): non-zero moves the child.
            ax.descendants()
                .filter(|d| d.has_tag_name("Constant"))
                .any(|c| text(c, "value").and_then(|v| v.parse::<f64>().ok()) != Some(0.0))
        })
}

/// Most XML nodes (elements, text, comments) a model may have: 4 million, about 200 MB of
/// parsed tree. Full-body models have tens of thousands (Rajagopal 2016: about 40,000).
pub const MAX_XML_NODES: u32 = 1 << 22;

/// A joint of a 4.x JointSet: its parent and child bodies and its centre in each, through
/// the joint's offset frames.
fn joint_of_set(j: Node) -> Result<OsimJoint, OsimError> {
    let name = j.attribute("name").unwrap_or("").to_string();
    let bad = |why: &str| OsimError::Bad {
        what: "joint",
        name: name.clone(),
        why: why.to_string(),
    };
    let parent_frame = text(j, "socket_parent_frame").ok_or_else(|| bad("no parent frame"))?;
    let child_frame = text(j, "socket_child_frame").ok_or_else(|| bad("no child frame"))?;
    // An offset frame of the joint, or a body itself.
    let resolve = |frame: &str| -> Result<(String, DVec3), OsimError> {
        let f = leaf(frame);
        let offset = child(j, "frames").and_then(|fs| {
            fs.children()
                .find(|c| c.has_tag_name("PhysicalOffsetFrame") && c.attribute("name") == Some(f))
        });
        match offset {
            Some(o) => {
                let parent =
                    text(o, "socket_parent").ok_or_else(|| bad("offset frame without parent"))?;
                let t = vec3("joint", &name, text(o, "translation"))?;
                Ok((leaf(parent).to_string(), t))
            }
            None => Ok((f.to_string(), DVec3::ZERO)),
        }
    };
    let (parent_body, centre_in_parent_m) = resolve(parent_frame)?;
    let (child_body, centre_in_child_m) = resolve(child_frame)?;
    Ok(OsimJoint {
        fixed_centre: !translates(j),
        name,
        parent_body,
        child_body,
        centre_in_parent_m,
        centre_in_child_m,
    })
}

pub fn parse(xml: &str) -> Result<OsimModel, OsimError> {
    let xml = xml.strip_prefix('\u{feff}').unwrap_or(xml);
    let options = roxmltree::ParsingOptions {
        nodes_limit: MAX_XML_NODES,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, options)
        .map_err(|e| OsimError::Xml(e.to_string()))?;
    let model = doc
        .descendants()
        .find(|n| n.has_tag_name("Model"))
        .ok_or_else(|| OsimError::Xml("no <Model> element".into()))?;
    let mut out = OsimModel {
        name: model.attribute("name").unwrap_or("").to_string(),
        ..OsimModel::default()
    };
    let set_objects = |tag: &str| {
        child(model, tag)
            .and_then(|s| child(s, "objects"))
            .map(|o| o.children().filter(|c| c.is_element()).collect::<Vec<_>>())
            .unwrap_or_default()
    };
    for b in set_objects("BodySet") {
        let name = b.attribute("name").unwrap_or("").to_string();
        let mass_kg = text(b, "mass")
            .and_then(|m| m.parse::<f64>().ok())
            .filter(|m| m.is_finite() && *m >= 0.0)
            .ok_or_else(|| OsimError::Bad {
                what: "body",
                name: name.clone(),
                why: "no valid <mass>".into(),
            })?;
        let mass_center_m = vec3("body", &name, text(b, "mass_center")).unwrap_or(DVec3::ZERO);
        // 4.x: `<inertia>Ixx Iyy Izz Ixy Ixz Iyz</inertia>`; 3.x: `<inertia_xx>` and so on.
        let inertia_kg_m2 = match text(b, "inertia") {
            Some(v) => {
                let v: Vec<f64> = v
                    .split_whitespace()
                    .filter_map(|x| x.parse().ok())
                    .collect();
                [0, 1, 2].map(|k| v.get(k).copied().unwrap_or(0.0))
            }
            None => ["inertia_xx", "inertia_yy", "inertia_zz"]
                .map(|t| text(b, t).and_then(|x| x.parse().ok()).unwrap_or(0.0)),
        }
        .map(|x: f64| if x.is_finite() && x >= 0.0 { x } else { 0.0 });
        // 3.x: the joint is nested in its child body.
        if let Some(jn) = child(b, "Joint").and_then(|j| j.children().find(|c| c.is_element())) {
            let jname = jn.attribute("name").unwrap_or("").to_string();
            if let Some(parent) = text(jn, "parent_body") {
                out.joints.push(OsimJoint {
                    centre_in_parent_m: vec3("joint", &jname, text(jn, "location_in_parent"))?,
                    centre_in_child_m: vec3("joint", &jname, text(jn, "location"))
                        .unwrap_or(DVec3::ZERO),
                    fixed_centre: !translates(jn),
                    name: jname,
                    parent_body: leaf(parent).to_string(),
                    child_body: name.clone(),
                });
            }
        }
        out.bodies.push(OsimBody {
            name,
            mass_kg,
            mass_center_m,
            inertia_kg_m2,
        });
    }
    for j in set_objects("JointSet") {
        out.joints.push(joint_of_set(j)?);
    }
    for m in set_objects("MarkerSet") {
        let name = m.attribute("name").unwrap_or("").to_string();
        let body = text(m, "socket_parent_frame")
            .or_else(|| text(m, "body"))
            .map(leaf)
            .ok_or_else(|| OsimError::Bad {
                what: "marker",
                name: name.clone(),
                why: "no parent frame".into(),
            })?
            .to_string();
        out.markers.push(OsimMarker {
            location_m: vec3("marker", &name, text(m, "location"))?,
            name,
            body,
        });
    }
    if out.bodies.is_empty() {
        return Err(OsimError::Xml("the model has no bodies".into()));
    }
    Ok(out)
}
