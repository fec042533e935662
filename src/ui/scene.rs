//! Builds the viewport's [`Scene`] from a trial at one instant: markers, skeleton bones,
//! force-plate outlines and measured ground-reaction arrows at the centre of pressure.

use glam::DVec3;

use crate::render::{floor_grid, outline_lines, Arrow, Cylinder, Scene, Sphere, UpAxis};
use crate::trial::{Axis, Side, Trial};

pub const LEFT: [f32; 4] = [0.35, 0.60, 0.95, 1.0];
pub const RIGHT: [f32; 4] = [0.93, 0.55, 0.25, 1.0];
pub const CENTRE: [f32; 4] = [0.85, 0.85, 0.82, 1.0];
pub const GRF_MEASURED: [f32; 4] = [0.30, 0.90, 0.35, 1.0];
pub const PLATE: [f32; 4] = [0.95, 0.78, 0.30, 1.0];
/// The centre of pressure's path on a plate.
pub const COP_PATH: [f32; 4] = [0.55, 0.95, 0.55, 1.0];
/// Arrow length per newton: 1 m for 1000 N.
pub const ARROW_M_PER_N: f64 = 0.001;

pub fn up_axis(a: Axis) -> UpAxis {
    if a == Axis::Y {
        UpAxis::Y
    } else {
        UpAxis::Z
    }
}

fn f(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

fn side_colour(label: &str) -> [f32; 4] {
    let bare = label.rsplit(':').next().unwrap_or(label);
    let lower = bare.to_ascii_lowercase();
    if lower.starts_with("l") && !lower.starts_with("lower") {
        LEFT
    } else if lower.starts_with("r") {
        RIGHT
    } else {
        CENTRE
    }
}

/// The centroid of the visible markers at a frame (the camera follows it).
pub fn centroid(trial: &Trial, frame: usize) -> Option<DVec3> {
    let (mut sum, mut n) = (DVec3::ZERO, 0);
    for m in 0..trial.markers.count() {
        let p = trial.markers.at(frame, m);
        if p.is_finite() {
            sum += p;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Everything drawn at time `time_s`: the trial's markers (and bones, for skeletal animation)
/// at the nearest frame, and its ground reactions (its own or its GRF file's).
pub fn build(scene: &mut Scene, trial: &Trial, time_s: f64) {
    build_with(scene, trial, time_s, &[]);
}

/// [`build`] leaving out the points that are not markers (`not_marker[i]` set: a model's
/// outputs stored as points, computed joint centres; see [`super::facts`]). Each plate with a
/// contact at this time also draws its centre of pressure's path over the contact so far.
pub fn build_with(
    scene: &mut Scene,
    trial: &Trial,
    time_s: f64,
    not_marker: &[Option<super::facts::NotAMarker>],
) {
    scene.clear();
    let up = up_axis(trial.vertical_axis);
    let frame = (trial.frame_at(time_s).max(0) as usize).min(trial.frames().saturating_sub(1));
    if trial.frames() > 0 {
        match &trial.skeleton {
            Some(sk) => {
                for (j, joint) in sk.joints.iter().enumerate() {
                    let p = sk.world(frame, j).translation;
                    if let Some(parent) = joint.parent {
                        let q = sk.world(frame, parent).translation;
                        if (p - q).length() > 1e-6 {
                            scene.cylinders.push(Cylinder {
                                start: f(q),
                                end: f(p),
                                radius: 0.025,
                                color: side_colour(&joint.name),
                            });
                        }
                    }
                    scene.spheres.push(Sphere {
                        center: f(p),
                        radius: 0.03,
                        color: [0.96, 0.96, 0.92, 1.0],
                    });
                }
            }
            None => {
                for (m, label) in trial.markers.labels.iter().enumerate() {
                    if not_marker.get(m).copied().flatten().is_some() {
                        continue;
                    }
                    let p = trial.markers.at(frame, m);
                    if p.is_finite() {
                        scene.spheres.push(Sphere {
                            center: f(p),
                            radius: 0.012,
                            color: side_colour(label),
                        });
                    }
                }
            }
        }
    }
    let source = (!trial.ground_reactions.is_empty()).then_some(trial);
    if let Some(src) = source {
        for plate in &src.force_plates {
            let corners: Vec<[f32; 3]> = plate.corners_m.iter().map(|&c| f(c)).collect();
            scene.lines.extend(outline_lines(&corners, PLATE));
        }
        for g in &src.ground_reactions {
            let i = ((time_s - g.first_time_s) * g.rate_hz).round();
            if i < 0.0 || i as usize >= g.len() {
                continue;
            }
            let i = i as usize;
            let (force, cop) = (g.force_n[i], g.cop_m[i]);
            if cop.is_finite() && force.is_finite() {
                scene.arrows.push(Arrow {
                    origin: f(cop),
                    vector: f(force * ARROW_M_PER_N),
                    radius: 0.012,
                    color: match g.side {
                        Some(Side::Left) => [0.30, 0.90, 0.75, 1.0],
                        _ => GRF_MEASURED,
                    },
                });
                // The centre of pressure's path over this contact so far (10 ms steps, at most
                // 1.5 s back).
                let step = ((g.rate_hz / 100.0).round() as usize).max(1);
                let mut prev = cop;
                let mut k = i;
                for _ in 0..150 {
                    let Some(j) = k.checked_sub(step) else { break };
                    let p = g.cop_m[j];
                    if !p.is_finite() {
                        break;
                    }
                    scene.lines.push(crate::render::Line {
                        a: f(prev),
                        b: f(p),
                        color: COP_PATH,
                    });
                    prev = p;
                    k = j;
                }
            }
        }
    }
    let mut grid = floor_grid(up, 3.0, 0.5);
    if let Some(c) = super::facts::marker_centroid(trial, not_marker, frame) {
        // Keep the grid under the subject: shift it by whole cells along the floor.
        let mut shift = c - c.dot(trial.vertical_axis.unit()) * trial.vertical_axis.unit();
        shift = (shift / 0.5).round() * 0.5;
        for l in &mut grid {
            for k in 0..3 {
                l.a[k] += shift[k] as f32;
                l.b[k] += shift[k] as f32;
            }
        }
    }
    scene.lines.extend(grid);
}

pub const GRF_ESTIMATED: [f32; 4] = [0.95, 0.25, 0.65, 1.0];
pub const COM: [f32; 4] = [0.98, 0.85, 0.25, 1.0];

/// The analysed body at a frame: every segment a cylinder whose radius is that of a
/// homogeneous cylinder of the segment's mass, spheres at the joints, the estimated ground
/// reactions as arrows (distinct from the measured ones), the centre of mass and its ground
/// projection.
pub fn add_model(scene: &mut Scene, a: &crate::dynamics::analysis::Analysis, frame: usize) {
    let c = &a.model.centres;
    if frame >= c.frames {
        return;
    }
    let (mut com, mut mass) = (DVec3::ZERO, 0.0);
    for s in &a.model.body.segments {
        let (Some(p), Some(d)) = (c.get(frame, &s.proximal), c.get(frame, &s.distal)) else {
            continue;
        };
        if !(p.is_finite() && d.is_finite()) {
            continue;
        }
        let colour = side_colour(&s.name);
        push_segment(scene, s, p, d, [colour[0], colour[1], colour[2], 0.9]);
        scene.spheres.push(Sphere {
            center: f(p),
            radius: (s.radius_m * 0.8).max(0.02) as f32,
            color: [0.96, 0.96, 0.92, 1.0],
        });
        com += (p + (d - p) * s.com_from_proximal) * s.mass_kg;
        mass += s.mass_kg;
    }
    for (force, cop) in [
        (&a.estimate.left_n, &a.estimate.left_cop_m),
        (&a.estimate.right_n, &a.estimate.right_cop_m),
    ] {
        let (fv, cv) = (force[frame], cop[frame]);
        if fv.length() > 1.0 && cv.is_finite() {
            scene.arrows.push(Arrow {
                origin: f(cv),
                vector: f(fv * ARROW_M_PER_N),
                radius: 0.014,
                color: GRF_ESTIMATED,
            });
        }
    }
    if mass > 0.0 {
        let com = com / mass;
        scene.spheres.push(Sphere {
            center: f(com),
            radius: 0.045,
            color: COM,
        });
        let floor = crate::dynamics::floor_height(&a.model, a.up);
        let ground = com - a.up * (com.dot(a.up) - floor);
        scene.spheres.push(Sphere {
            center: f(ground),
            radius: 0.025,
            color: [COM[0], COM[1], COM[2], 0.6],
        });
    }
}

/// One segment from `p` (proximal) to `d` (distal): a cylinder of its mass radius; the head a
/// sphere of its mass (homogeneous, the cylinders' density) at its centre of mass, on a neck
/// from the proximal centre. A cylinder from the neck to the head's markers leaned 25–55°
/// forward on gait2354-style sets, whose top-of-head marker sits on the front of the head and
/// whose neck is the acromia's mid-point (the shoulders' back); the sphere sits where the model
/// puts the head's mass.
fn push_segment(
    scene: &mut Scene,
    s: &crate::model::body::BodySegment,
    p: DVec3,
    d: DVec3,
    color: [f32; 4],
) {
    if s.de_leva == crate::model::anthropometry::Segment::Head && s.mass_kg > 0.0 {
        let com = p + (d - p) * s.com_from_proximal;
        let radius_m = (3.0 * s.mass_kg
            / (4.0 * std::f64::consts::PI * crate::model::anthropometry::SEGMENT_DENSITY_KG_M3))
            .cbrt();
        scene.spheres.push(Sphere {
            center: f(com),
            radius: radius_m as f32,
            color,
        });
        scene.cylinders.push(Cylinder {
            start: f(p),
            end: f(com),
            // Half the head's own mass radius: scaled as every segment's cylinder is.
            radius: (0.5 * s.radius_m) as f32,
            color,
        });
        return;
    }
    scene.cylinders.push(Cylinder {
        start: f(p),
        end: f(d),
        radius: s.radius_m as f32,
        color,
    });
}

/// The adapted motion's skeleton and estimated ground reactions: translucent cyan.
pub const GHOST: [f32; 4] = [0.55, 0.95, 1.0, 0.38];
pub const GHOST_GRF: [f32; 4] = [0.70, 1.0, 0.95, 0.55];

/// The adapted motion at a frame, drawn over the original as a ghost: every segment a
/// translucent cylinder of its (adapted) mass radius, the joints, the estimated ground reactions.
pub fn add_ghost(scene: &mut Scene, a: &crate::dynamics::analysis::Analysis, frame: usize) {
    let c = &a.model.centres;
    if frame >= c.frames {
        return;
    }
    for s in &a.model.body.segments {
        let (Some(p), Some(d)) = (c.get(frame, &s.proximal), c.get(frame, &s.distal)) else {
            continue;
        };
        if !(p.is_finite() && d.is_finite()) {
            continue;
        }
        push_segment(scene, s, p, d, GHOST);
        scene.spheres.push(Sphere {
            center: f(p),
            radius: (s.radius_m * 0.8).max(0.02) as f32,
            color: GHOST,
        });
    }
    for (force, cop) in [
        (&a.estimate.left_n, &a.estimate.left_cop_m),
        (&a.estimate.right_n, &a.estimate.right_cop_m),
    ] {
        let (Some(&fv), Some(&cv)) = (force.get(frame), cop.get(frame)) else {
            continue;
        };
        if fv.length() > 1.0 && cv.is_finite() {
            scene.arrows.push(Arrow {
                origin: f(cv),
                vector: f(fv * ARROW_M_PER_N),
                radius: 0.014,
                color: GHOST_GRF,
            });
        }
    }
}

/// The box around a model's articular centres at a frame (min, max); the camera frames a
/// ghost with it.
pub fn centres_bounds(
    c: &crate::model::markerset::Centres,
    frame: usize,
) -> Option<(DVec3, DVec3)> {
    if frame >= c.frames {
        return None;
    }
    let mut out: Option<(DVec3, DVec3)> = None;
    for k in 0..c.names.len() {
        let p = c.at(frame, k);
        if p.is_finite() {
            out = Some(out.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        }
    }
    out
}
