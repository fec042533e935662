//! glTF 2.0: skinned animations read as a motion (the skin's joints become the skeleton and
//! virtual markers at the joint centres, as for BVH), and the analysed skeleton written as a
//! binary `.glb` that Blender and web viewers open: one animated cylinder per segment, sized by
//! its mass (homogeneous cylinder radius), joints as an animated skin, ground-reaction arrows as
//! animated nodes.
//!
//! glTF is Y-up in metres; a Z-up trial is written with (x, y, z) → (x, z, −y).

use std::collections::HashMap;

use glam::{DAffine3, DQuat, DVec3, Quat, Vec3};
use serde_json::{json, Value};

use crate::io::TextError;
use crate::trial::{Axis, Format, Markers, Skeleton, SkeletonJoint, Trial};

fn err(why: impl Into<String>) -> TextError {
    TextError {
        line: 0,
        why: why.into(),
    }
}

/// Reads a skinned animation. `external` resolves a buffer URI (a `.bin` beside a `.gltf`).
pub fn read(bytes: &[u8], external: &dyn Fn(&str) -> Option<Vec<u8>>) -> Result<Trial, TextError> {
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| err(format!("not a valid glTF: {e}")))?;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in g.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g
                .blob
                .clone()
                .ok_or_else(|| err("the GLB has no binary chunk"))?,
            gltf::buffer::Source::Uri(uri) => {
                if uri.starts_with("data:") {
                    return Err(err(
                        "embedded base64 buffers are not supported: save as .glb or with a .bin",
                    ));
                }
                external(uri)
                    .ok_or_else(|| err(format!("buffer '{uri}' not found beside the file")))?
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} holds {} bytes, the file says {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let doc = &g.document;
    let skin = doc
        .skins()
        .next()
        .ok_or_else(|| err("no skin: not a skeletal animation"))?;
    let joints: Vec<gltf::Node> = skin.joints().collect();
    if joints.is_empty() {
        return Err(err("the skin has no joints"));
    }
    let anim = doc.animations().next().ok_or_else(|| err("no animation"))?;
    // Parent of every node.
    let mut parent: HashMap<usize, usize> = HashMap::new();
    for n in doc.nodes() {
        for c in n.children() {
            parent.insert(c.index(), n.index());
        }
    }
    // Keyframes per node and property.
    type Track = (Vec<f32>, Vec<[f32; 4]>);
    let mut tracks: HashMap<(usize, u8), Track> = HashMap::new();
    let mut times: Vec<f32> = Vec::new();
    for ch in anim.channels() {
        let reader = ch.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let Some(input) = reader.read_inputs() else {
            continue;
        };
        let input: Vec<f32> = input.collect();
        let (kind, values): (u8, Vec<[f32; 4]>) = match reader.read_outputs() {
            Some(gltf::animation::util::ReadOutputs::Translations(t)) => {
                (0, t.map(|v| [v[0], v[1], v[2], 0.0]).collect())
            }
            Some(gltf::animation::util::ReadOutputs::Rotations(r)) => (1, r.into_f32().collect()),
            Some(gltf::animation::util::ReadOutputs::Scales(s)) => {
                (2, s.map(|v| [v[0], v[1], v[2], 0.0]).collect())
            }
            _ => continue,
        };
        if values.len() != input.len() {
            return Err(err(format!(
                "animation channel of node {}: {} times, {} values",
                ch.target().node().index(),
                input.len(),
                values.len()
            )));
        }
        if input.len() > times.len() {
            times = input.clone();
        }
        tracks.insert((ch.target().node().index(), kind), (input, values));
    }
    let frames = times.len();
    if frames < 2 {
        return Err(err("the animation has fewer than two keyframes"));
    }
    let dt = f64::from(times[frames - 1] - times[0]) / (frames - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(err("keyframe times do not increase"));
    }
    // Value of a track at a time (nearest keyframe at or before; tracks are sampled together
    // in files made frame by frame).
    let sample = |tr: &Track, t: f32| -> [f32; 4] {
        let i = tr.0.partition_point(|&x| x <= t + 1e-6).saturating_sub(1);
        tr.1[i.min(tr.1.len() - 1)]
    };
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let local = |node: usize, t: f32| -> DAffine3 {
        let (mut tr, mut rot, mut sc) = nodes[node].transform().decomposed();
        if let Some(k) = tracks.get(&(node, 0)) {
            let v = sample(k, t);
            tr = [v[0], v[1], v[2]];
        }
        if let Some(k) = tracks.get(&(node, 1)) {
            rot = sample(k, t);
        }
        if let Some(k) = tracks.get(&(node, 2)) {
            let v = sample(k, t);
            sc = [v[0], v[1], v[2]];
        }
        DAffine3::from_scale_rotation_translation(
            Vec3::from(sc).as_dvec3(),
            Quat::from_array(rot).normalize().as_dquat(),
            Vec3::from(tr).as_dvec3(),
        )
    };
    let index_of: HashMap<usize, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, n)| (n.index(), i))
        .collect();
    let labels: Vec<String> = joints
        .iter()
        .map(|n| n.name().map_or(format!("joint{}", n.index()), String::from))
        .collect();
    let mut markers = Markers::new(labels.clone(), frames);
    let mut world_from_joint = Vec::with_capacity(frames * joints.len());
    for (f, &t) in times.iter().enumerate() {
        for (j, n) in joints.iter().enumerate() {
            // World transform through every ancestor (joints or not).
            let mut w = local(n.index(), t);
            let mut p = parent.get(&n.index()).copied();
            let mut guard = 0;
            while let Some(pi) = p {
                w = local(pi, t) * w;
                p = parent.get(&pi).copied();
                guard += 1;
                if guard > nodes.len() {
                    return Err(err("the node hierarchy has a cycle"));
                }
            }
            markers.set(f, j, w.translation);
            world_from_joint.push(w);
        }
    }
    let mut trial = Trial::empty(Format::Gltf);
    trial.point_rate_hz = crate::io::snap_rate_hz(1.0 / dt);
    trial.first_frame_time_s = f64::from(times[0]);
    trial.vertical_axis = Axis::Y;
    trial.markers = markers;
    trial.skeleton = Some(Skeleton {
        joints: joints
            .iter()
            .enumerate()
            .map(|(i, n)| SkeletonJoint {
                name: labels[i].clone(),
                parent: parent
                    .get(&n.index())
                    .and_then(|p| index_of.get(p).copied()),
                offset_m: Vec3::from(n.transform().decomposed().0).as_dvec3(),
            })
            .collect(),
        world_from_joint,
        end_sites: Vec::new(),
    });
    Ok(trial)
}

/// What to draw in the written file.
pub struct GlbScene<'a> {
    pub rate_hz: f64,
    pub first_time_s: f64,
    pub up: Axis,
    /// Joint centres: name and trajectory (lab frame).
    pub joints: Vec<(&'a str, &'a [DVec3])>,
    /// Segments: name, proximal and distal trajectories, radius, side colour.
    pub segments: Vec<(String, &'a [DVec3], &'a [DVec3], f64)>,
    /// Arrows: name, origin and force (N) trajectories.
    pub arrows: Vec<(String, Vec<DVec3>, Vec<DVec3>)>,
}

struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn push(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: &str,
        component: u32,
        min_max: Option<(Vec<f32>, Vec<f32>)>,
        target: Option<u32>,
    ) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        let mut view = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.views.push(view);
        let mut acc = json!({"bufferView": self.views.len() - 1, "componentType": component, "count": count, "type": kind});
        if let Some((min, max)) = min_max {
            acc["min"] = json!(min);
            acc["max"] = json!(max);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }
    fn vec3(&mut self, v: &[[f32; 3]], bounds: bool, target: Option<u32>) -> usize {
        let bytes: Vec<u8> = v
            .iter()
            .flat_map(|p| p.iter().flat_map(|x| x.to_le_bytes()))
            .collect();
        let mm = bounds.then(|| {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in v {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (lo.to_vec(), hi.to_vec())
        });
        self.push(&bytes, v.len(), "VEC3", 5126, mm, target)
    }
}

fn to_gltf(p: DVec3, up: Axis) -> [f32; 3] {
    let q = match up {
        Axis::Z => DVec3::new(p.x, p.z, -p.y),
        Axis::X => DVec3::new(p.y, p.x, p.z),
        Axis::Y => p,
    };
    let q = if q.is_finite() { q } else { DVec3::ZERO };
    [q.x as f32, q.y as f32, q.z as f32]
}

/// Writes a `.glb`.
pub fn write_glb(scene: &GlbScene) -> Vec<u8> {
    let frames = scene.joints.first().map_or(0, |j| j.1.len());
    let mut bin = Bin {
        data: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    // Unit cylinder along +Y from 0 to 1, radius 1.
    let seg = 16;
    let (mut pos, mut nrm, mut idx): (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u16>) =
        (vec![], vec![], vec![]);
    for i in 0..=seg {
        let a = i as f32 / seg as f32 * std::f32::consts::TAU;
        let (s, c) = a.sin_cos();
        for y in [0.0, 1.0] {
            pos.push([c, y, s]);
            nrm.push([c, 0.0, s]);
        }
    }
    for i in 0..seg as u16 {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        idx.extend([a, c, b, b, c, d]);
    }
    let pos_acc = bin.vec3(&pos, true, Some(34962));
    let nrm_acc = bin.vec3(&nrm, false, Some(34962));
    let idx_bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
    let idx_acc = bin.push(&idx_bytes, idx.len(), "SCALAR", 5123, None, Some(34963));
    let colours = [
        [0.35, 0.6, 0.95, 1.0],
        [0.93, 0.55, 0.25, 1.0],
        [0.85, 0.85, 0.82, 1.0],
        [0.3, 0.9, 0.35, 1.0],
    ];
    let materials: Vec<Value> = colours.iter().map(|c| json!({"pbrMetallicRoughness": {"baseColorFactor": c, "metallicFactor": 0.0, "roughnessFactor": 0.8}})).collect();
    let meshes: Vec<Value> = (0..colours.len())
        .map(|m| json!({"primitives": [{"attributes": {"POSITION": pos_acc, "NORMAL": nrm_acc}, "indices": idx_acc, "material": m}]}))
        .collect();
    let times: Vec<f32> = (0..frames)
        .map(|f| (scene.first_time_s + f as f64 / scene.rate_hz) as f32)
        .collect();
    let t_bytes: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
    let t_acc = bin.push(
        &t_bytes,
        frames,
        "SCALAR",
        5126,
        Some((vec![times[0]], vec![times[frames.saturating_sub(1)]])),
        None,
    );
    let mut nodes: Vec<Value> = vec![
        json!({"name": "locoproof", "children": []}),
        json!({"name": "skeleton", "children": []}),
    ];
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let add_track = |node: usize,
                     path: &str,
                     acc: usize,
                     samplers: &mut Vec<Value>,
                     channels: &mut Vec<Value>| {
        samplers.push(json!({"input": t_acc, "output": acc, "interpolation": "LINEAR"}));
        channels
            .push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}));
    };
    let mut joint_nodes = Vec::new();
    for (name, traj) in &scene.joints {
        let n = nodes.len();
        let t: Vec<[f32; 3]> = traj.iter().map(|p| to_gltf(*p, scene.up)).collect();
        nodes.push(json!({"name": name, "translation": t.first().copied().unwrap_or([0.0; 3])}));
        let acc = bin.vec3(&t, false, None);
        add_track(n, "translation", acc, &mut samplers, &mut channels);
        joint_nodes.push(n);
    }
    nodes[1]["children"] = json!(joint_nodes);
    let mut top = vec![1usize];
    let cylinder_tracks =
        |bin: &mut Bin, a: &[DVec3], b: &[DVec3], radius: &dyn Fn(usize) -> f64| {
            let mut tr = Vec::with_capacity(frames);
            let mut rot: Vec<u8> = Vec::with_capacity(frames * 16);
            let mut sc = Vec::with_capacity(frames);
            for f in 0..frames {
                let (p, q) = (
                    DVec3::from_array(to_gltf(a[f], scene.up).map(f64::from)),
                    DVec3::from_array(to_gltf(b[f], scene.up).map(f64::from)),
                );
                let d = q - p;
                let len = d.length();
                let r = DQuat::from_rotation_arc(DVec3::Y, d.normalize_or(DVec3::Y));
                tr.push([p.x as f32, p.y as f32, p.z as f32]);
                for x in r.to_array() {
                    rot.extend((x as f32).to_le_bytes());
                }
                let rad = radius(f).max(1e-6) as f32;
                sc.push([rad, len.max(1e-6) as f32, rad]);
            }
            let ta = bin.vec3(&tr, false, None);
            let ra = bin.push(&rot, frames, "VEC4", 5126, None, None);
            let sa = bin.vec3(&sc, false, None);
            (ta, ra, sa)
        };
    for (name, a, b, radius) in &scene.segments {
        let n = nodes.len();
        let material = if name.starts_with("l_") {
            0
        } else if name.starts_with("r_") {
            1
        } else {
            2
        };
        nodes.push(json!({"name": name, "mesh": material}));
        let (ta, ra, sa) = cylinder_tracks(&mut bin, a, b, &|_| *radius);
        add_track(n, "translation", ta, &mut samplers, &mut channels);
        add_track(n, "rotation", ra, &mut samplers, &mut channels);
        add_track(n, "scale", sa, &mut samplers, &mut channels);
        top.push(n);
    }
    for (name, origin, force) in &scene.arrows {
        let n = nodes.len();
        nodes.push(json!({"name": name, "mesh": 3}));
        let tip: Vec<DVec3> = origin
            .iter()
            .zip(force)
            .map(|(o, f)| *o + *f * 0.001)
            .collect();
        let loaded: Vec<bool> = force.iter().map(|f| f.length() > 1.0).collect();
        let (ta, ra, sa) = cylinder_tracks(&mut bin, origin, &tip, &|f| {
            if loaded[f] {
                0.012
            } else {
                0.0
            }
        });
        add_track(n, "translation", ta, &mut samplers, &mut channels);
        add_track(n, "rotation", ra, &mut samplers, &mut channels);
        add_track(n, "scale", sa, &mut samplers, &mut channels);
        top.push(n);
    }
    nodes[0]["children"] = json!(top);
    while !bin.data.len().is_multiple_of(4) {
        bin.data.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "locoproof"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "skins": [{"name": "skeleton", "joints": joint_nodes, "skeleton": 1}],
        "animations": [{"name": "motion", "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": bin.data.len()}],
        "bufferViews": bin.views,
        "accessors": bin.accessors,
    });
    let mut js = serde_json::to_vec(&doc).unwrap_or_default();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.data.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(js);
    out.extend((bin.data.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin.data);
    out
}
