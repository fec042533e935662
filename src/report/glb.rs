//! The analysed skeleton as an animated glTF scene (`analyze --glb`).

use glam::DVec3;

use crate::io::gltf::GlbScene;
use crate::trial::Axis;

/// The scene of an analysed trial: chain centres, body segments (cylinders sized by mass) and
/// the estimated ground-reaction arrows.
pub fn scene_of<'a>(
    a: &'a crate::dynamics::analysis::Analysis,
    up: Axis,
    first_time_s: f64,
) -> GlbScene<'a> {
    let c = &a.model.centres;
    let chain = a.model.posture().names;
    let joints: Vec<(&str, &[DVec3])> = c
        .names
        .iter()
        .filter(|n| chain.contains(n))
        .filter_map(|n| c.trajectory(n).map(|t| (n.as_str(), t)))
        .collect();
    let segments = a
        .model
        .body
        .segments
        .iter()
        .filter_map(|s| {
            Some((
                s.name.clone(),
                c.trajectory(&s.proximal)?,
                c.trajectory(&s.distal)?,
                s.radius_m,
            ))
        })
        .collect();
    let arrows = vec![
        (
            "grf_left".to_string(),
            a.estimate.left_cop_m.clone(),
            a.estimate.left_n.clone(),
        ),
        (
            "grf_right".to_string(),
            a.estimate.right_cop_m.clone(),
            a.estimate.right_n.clone(),
        ),
    ];
    GlbScene {
        rate_hz: a.rate_hz,
        first_time_s,
        up,
        joints,
        segments,
        arrows,
    }
}
