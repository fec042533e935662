//! glTF 2.0: skinned animations read as a motion (the skin's joints become the skeleton and
//! virtual markers at the joint centres, as for BVH), and the analysed skeleton written as a
//! binary `.glb` that Blender and web viewers open: one animated cylinder per segment, sized by
//! its mass (homogeneous cylinder radius), joints as an animated skin, ground-reaction arrows as
//! animated nodes.
//!
//! glTF is Y-up in metres; a Z-up trial is written with (x, y, z) → (x, z, −y).

use std::collections::HashMap;
use std::path::Path;

use glam::{DAffine3, DMat4, DQuat, DVec3, Vec3};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::io::TextError;
use crate::trial::{Axis, Format, Markers, Skeleton, SkeletonJoint, Trial};

fn err(why: impl Into<String>) -> TextError {
    TextError {
        line: 0,
        why: why.into(),
    }
}

/// Bytes of memory (decoded keyframes at 16 bytes, joint poses at 120 bytes, node transforms
/// computed at 16 bytes) a file may ask for per byte it holds (its own bytes and the buffers it
/// loads), beyond [`MEMORY_SLACK_BYTES`]. A glTF written frame by frame asks for about 5 per
/// byte (and 12 for many joints with translations only); a skin of a million joints in 2 MB
/// would ask for gigabytes.
pub const MEMORY_PER_BYTE: u64 = 32;
/// Memory always allowed whatever the size: 64 MiB.
pub const MEMORY_SLACK_BYTES: u64 = 64 << 20;
/// Largest buffer read (from a file beside the glTF or a `data:` URI): 1 GiB.
pub const MAX_BUFFER_BYTES: u64 = 1 << 30;

// ---- The JSON of a glTF document: only what the reader uses, every index checked below. ----

#[derive(Deserialize, Default)]
#[serde(default)]
struct Doc {
    asset: Option<Value>,
    buffers: Vec<BufferJ>,
    #[serde(rename = "bufferViews")]
    buffer_views: Vec<ViewJ>,
    accessors: Vec<AccessorJ>,
    nodes: Vec<NodeJ>,
    skins: Vec<SkinJ>,
    animations: Vec<AnimationJ>,
}

#[derive(Deserialize)]
struct BufferJ {
    uri: Option<String>,
    #[serde(rename = "byteLength")]
    byte_length: u64,
}

#[derive(Deserialize)]
struct ViewJ {
    buffer: usize,
    #[serde(rename = "byteOffset", default)]
    byte_offset: u64,
    #[serde(rename = "byteLength")]
    byte_length: u64,
    #[serde(rename = "byteStride")]
    byte_stride: Option<u64>,
}

#[derive(Deserialize)]
struct AccessorJ {
    #[serde(rename = "bufferView")]
    buffer_view: Option<usize>,
    #[serde(rename = "byteOffset", default)]
    byte_offset: u64,
    #[serde(rename = "componentType")]
    component_type: u32,
    #[serde(default)]
    normalized: bool,
    count: u64,
    #[serde(rename = "type")]
    kind: String,
    sparse: Option<Value>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct NodeJ {
    name: Option<String>,
    children: Vec<usize>,
    matrix: Option<Vec<f64>>,
    translation: Option<Vec<f64>>,
    rotation: Option<Vec<f64>>,
    scale: Option<Vec<f64>>,
}

#[derive(Deserialize)]
struct SkinJ {
    joints: Vec<usize>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct AnimationJ {
    channels: Vec<ChannelJ>,
    samplers: Vec<SamplerJ>,
}

#[derive(Deserialize)]
struct ChannelJ {
    sampler: usize,
    target: TargetJ,
}

#[derive(Deserialize)]
struct TargetJ {
    node: Option<usize>,
    path: String,
}

#[derive(Deserialize)]
struct SamplerJ {
    input: usize,
    output: usize,
    interpolation: Option<String>,
}

/// Reads a buffer named by a URI (not `data:`), at most the given number of bytes.
pub type External<'a> = &'a dyn Fn(&str, u64) -> Result<Vec<u8>, String>;

/// A node's translation, rotation (x, y, z, w) and scale.
type Trs = ([f32; 3], [f32; 4], [f32; 3]);

/// What a file may still allocate (see [`MEMORY_PER_BYTE`]).
struct Budget {
    left: u64,
    allowed: u64,
}

impl Budget {
    fn new(bytes: u64) -> Budget {
        let allowed = bytes
            .saturating_mul(MEMORY_PER_BYTE)
            .saturating_add(MEMORY_SLACK_BYTES);
        Budget {
            left: allowed,
            allowed,
        }
    }
    /// Adds the bytes of a buffer loaded from elsewhere.
    fn add_input(&mut self, bytes: u64) {
        let more = bytes.saturating_mul(MEMORY_PER_BYTE);
        self.left = self.left.saturating_add(more);
        self.allowed = self.allowed.saturating_add(more);
    }
    fn take(&mut self, what: impl FnOnce() -> String, bytes: u64) -> Result<(), TextError> {
        if bytes > self.left {
            return Err(err(format!(
                "{} needs {} MB, more than the file's bytes allow ({} MB in all: {MEMORY_PER_BYTE} bytes per byte read + {} MB)",
                what(),
                bytes / 1_000_000,
                self.allowed / 1_000_000,
                MEMORY_SLACK_BYTES >> 20
            )));
        }
        self.left -= bytes;
        Ok(())
    }
}

/// The JSON and binary chunks of a GLB, or the text of a `.gltf` (no binary chunk).
fn container(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), TextError> {
    if !bytes.starts_with(b"glTF") {
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        return Ok((text, None));
    }
    let word = |at: usize| -> Result<u32, TextError> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| err(format!("GLB header cut at byte {}", bytes.len())))
    };
    let version = word(4)?;
    if version != 2 {
        return Err(err(format!("GLB version {version}: only glTF 2.0 is read")));
    }
    let total = word(8)? as usize;
    if total > bytes.len() {
        return Err(err(format!(
            "GLB header says {total} bytes, the file has {}",
            bytes.len()
        )));
    }
    let mut chunks = Vec::new();
    let mut at = 12usize;
    while at + 8 <= total {
        let len = word(at)? as usize;
        let kind = word(at + 4)?;
        let start = at + 8;
        let end = start
            .checked_add(len)
            .filter(|&e| e <= total)
            .ok_or_else(|| {
                err(format!(
                    "GLB chunk at byte {at} of {len} bytes runs past the end ({total} bytes)"
                ))
            })?;
        chunks.push((kind, &bytes[start..end]));
        at = end.next_multiple_of(4);
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.first() {
        Some(&(JSON, json)) => {
            let bin = chunks.get(1).filter(|c| c.0 == BIN).map(|c| c.1);
            Ok((json, bin))
        }
        _ => Err(err("the GLB's first chunk is not JSON")),
    }
}

/// Decodes standard base64 (padding optional), or `None` on a character outside it.
fn base64(text: &str) -> Option<Vec<u8>> {
    let text = text.trim_end_matches('=');
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// `%XX` escapes decoded (a URI's path), or `None` when they are malformed or not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The file that the buffer `uri` of a glTF in `dir` names, checked as [`read_beside`] says.
fn resolve_beside(dir: &Path, uri: &str) -> Result<std::path::PathBuf, String> {
    let refuse = |why: &str| {
        Err(format!(
            "buffer '{uri}': {why}; only files beside the glTF are read"
        ))
    };
    if uri
        .split('/')
        .next()
        .is_some_and(|first| first.contains(':'))
    {
        return refuse("a URI with a scheme");
    }
    let Some(decoded) = percent_decode(uri) else {
        return refuse("a malformed %-escape");
    };
    if decoded.starts_with(['/', '\\']) || decoded.contains('\0') {
        return refuse("an absolute path");
    }
    let mut rel = std::path::PathBuf::new();
    for part in decoded.split(['/', '\\']) {
        match part {
            "." => {}
            "" | ".." => return refuse("a path out of the folder"),
            p => rel.push(p),
        }
    }
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let path = dir.join(&rel);
    let (Ok(real_dir), Ok(real)) = (std::fs::canonicalize(dir), std::fs::canonicalize(&path))
    else {
        return Err(format!(
            "buffer '{uri}' not found beside the file ({})",
            path.display()
        ));
    };
    if !real.starts_with(&real_dir) {
        return refuse("a link to a file out of the folder");
    }
    match std::fs::metadata(&real) {
        Ok(m) if m.is_file() => {}
        Ok(_) => return refuse("not a regular file"),
        Err(e) => return Err(format!("buffer '{uri}': {e}")),
    }
    Ok(real)
}

/// The files beside a glTF in `dir` that its buffers name and [`read_beside`] would read (what
/// a command must never write onto); `data:` URIs, refused URIs and missing files are none.
pub fn buffer_files(dir: &Path, bytes: &[u8]) -> Vec<std::path::PathBuf> {
    #[derive(Deserialize)]
    struct Uris {
        #[serde(default)]
        buffers: Vec<UriJ>,
    }
    #[derive(Deserialize)]
    struct UriJ {
        uri: Option<String>,
    }
    let Ok((json, _)) = container(bytes) else {
        return Vec::new();
    };
    let Ok(doc) = serde_json::from_slice::<Uris>(json) else {
        return Vec::new();
    };
    doc.buffers
        .iter()
        .filter_map(|b| b.uri.as_deref())
        .filter(|u| !u.starts_with("data:"))
        .filter_map(|u| resolve_beside(dir, u).ok())
        .collect()
}

/// Reads the buffer a glTF names by `uri` from `dir`, the folder of the glTF: only a relative
/// path without `..` to a regular file that is inside `dir` once symlinks are followed; at most
/// `max_bytes` are read. Absolute paths, other folders, schemes (`file:`, `http:`) and devices
/// are refused, so that a file opened from a download folder makes the tool read nothing else.
pub fn read_beside(dir: &Path, uri: &str, max_bytes: u64) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let real = resolve_beside(dir, uri)?;
    let file = std::fs::File::open(&real).map_err(|e| format!("buffer '{uri}': {e}"))?;
    let mut out = Vec::new();
    file.take(max_bytes.min(MAX_BUFFER_BYTES))
        .read_to_end(&mut out)
        .map_err(|e| format!("buffer '{uri}': {e}"))?;
    Ok(out)
}

/// The data of the buffers that the animation uses, loaded on demand.
struct Buffers<'a> {
    doc: &'a Doc,
    bin: Option<&'a [u8]>,
    external: External<'a>,
    loaded: HashMap<usize, Vec<u8>>,
}

impl Buffers<'_> {
    fn get(&mut self, index: usize, budget: &mut Budget) -> Result<&[u8], TextError> {
        if !self.loaded.contains_key(&index) {
            let b = self
                .doc
                .buffers
                .get(index)
                .ok_or_else(|| err(format!("buffer {index} does not exist")))?;
            let data = match &b.uri {
                None => {
                    let bin = self.bin.ok_or_else(|| {
                        err(format!(
                            "buffer {index} has no uri and the file no binary chunk"
                        ))
                    })?;
                    // The binary chunk is part of the file's bytes (already in the budget).
                    bin.to_vec()
                }
                Some(uri) if uri.starts_with("data:") => {
                    let (head, data) = uri.split_once(',').unwrap_or((uri, ""));
                    if !head.ends_with(";base64") {
                        return Err(err(format!(
                            "buffer {index}: a data: URI that is not base64"
                        )));
                    }
                    // Bounded by the URI, which is in the file.
                    base64(data).ok_or_else(|| {
                        err(format!("buffer {index}: the data: URI is not valid base64"))
                    })?
                }
                Some(uri) => {
                    let data = (self.external)(uri, b.byte_length).map_err(err)?;
                    budget.add_input(data.len() as u64);
                    data
                }
            };
            if (data.len() as u64) < b.byte_length {
                return Err(err(format!(
                    "buffer {index} holds {} bytes, the file says {}",
                    data.len(),
                    b.byte_length
                )));
            }
            self.loaded.insert(index, data);
        }
        Ok(self.loaded.get(&index).map_or(&[][..], Vec::as_slice))
    }
}

/// Bytes per component of a glTF component type.
fn component_bytes(t: u32) -> Option<u64> {
    match t {
        5120 | 5121 => Some(1),
        5122 | 5123 => Some(2),
        5125 | 5126 => Some(4),
        _ => None,
    }
}

/// Reads accessor `index` as `width`-wide f32 rows. Keyframe times, translations and scales
/// must be floats; rotations may also be normalised integers (glTF 2.0 §5.1 "Animations").
fn read_accessor(
    doc: &Doc,
    buffers: &mut Buffers,
    budget: &mut Budget,
    index: usize,
    width: usize,
    allow_normalized: bool,
) -> Result<Vec<[f32; 4]>, TextError> {
    let a = doc
        .accessors
        .get(index)
        .ok_or_else(|| err(format!("accessor {index} does not exist")))?;
    let what = |why: String| err(format!("accessor {index}: {why}"));
    let want = ["SCALAR", "VEC2", "VEC3", "VEC4"][width - 1];
    if a.kind != want {
        return Err(what(format!("type {}, expected {want}", a.kind)));
    }
    if a.sparse.is_some() {
        return Err(what("sparse accessors are not supported".into()));
    }
    let size = component_bytes(a.component_type)
        .ok_or_else(|| what(format!("unknown component type {}", a.component_type)))?;
    let float = a.component_type == 5126;
    let normalized_ok = allow_normalized && a.normalized && a.component_type != 5125;
    if !(float || normalized_ok) {
        return Err(what(format!(
            "component type {} is not allowed here (float{})",
            a.component_type,
            if allow_normalized {
                ", or normalized byte or short"
            } else {
                ""
            }
        )));
    }
    let view_index = a
        .buffer_view
        .ok_or_else(|| what("no bufferView (a keyframe accessor must have data)".into()))?;
    let view = doc
        .buffer_views
        .get(view_index)
        .ok_or_else(|| what(format!("bufferView {view_index} does not exist")))?;
    let elem = size * width as u64;
    let stride = match view.byte_stride {
        None => elem,
        Some(s) if s >= elem && s <= 252 => s,
        Some(s) => return Err(what(format!("byteStride {s} (elements of {elem} bytes)"))),
    };
    let count = a.count;
    let span = count
        .checked_sub(1)
        .map_or(Some(0), |n| n.checked_mul(stride)?.checked_add(elem))
        .and_then(|n| n.checked_add(a.byte_offset))
        .filter(|&n| n <= view.byte_length)
        .ok_or_else(|| {
            what(format!(
                "{count} elements of {elem} bytes from byte {} do not fit bufferView {view_index} ({} bytes)",
                a.byte_offset, view.byte_length
            ))
        })?;
    let _ = span;
    let data = buffers.get(view.buffer, budget)?;
    budget.take(
        || format!("accessor {index} ({count} elements)"),
        count.saturating_mul(16),
    )?;
    let start = view
        .byte_offset
        .checked_add(a.byte_offset)
        .ok_or_else(|| what("byte offsets overflow".into()))?;
    let end = view.byte_offset.checked_add(view.byte_length);
    if end.is_none_or(|e| e > data.len() as u64) {
        return Err(what(format!(
            "bufferView {view_index} ({} bytes from byte {}) runs past buffer {} ({} bytes)",
            view.byte_length,
            view.byte_offset,
            view.buffer,
            data.len()
        )));
    }
    let start = start as usize;
    let (size, stride) = (size as usize, stride as usize);
    let mut out = Vec::with_capacity(count as usize);
    for i in 0..count as usize {
        let at = start + i * stride;
        let mut v = [0f32; 4];
        for (k, x) in v.iter_mut().enumerate().take(width) {
            let b = &data[at + k * size..at + (k + 1) * size];
            *x = match a.component_type {
                5126 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                5120 => (f32::from(b[0] as i8) / 127.0).max(-1.0),
                5121 => f32::from(b[0]) / 255.0,
                5122 => (f32::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0),
                _ => f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
            };
        }
        out.push(v);
    }
    Ok(out)
}

/// A node's rest transform (matrix, or translation–rotation–scale).
fn rest_pose(n: &NodeJ, index: usize) -> Result<Trs, TextError> {
    let what = |field: &str, want: usize| {
        err(format!(
            "node {index}: {field} must be {want} finite numbers"
        ))
    };
    let arr =
        |v: &Option<Vec<f64>>, field: &str, want: usize| -> Result<Option<Vec<f32>>, TextError> {
            match v {
                None => Ok(None),
                Some(v) if v.len() == want && v.iter().all(|x| x.is_finite()) => {
                    Ok(Some(v.iter().map(|&x| x as f32).collect()))
                }
                Some(_) => Err(what(field, want)),
            }
        };
    if let Some(m) = arr(&n.matrix, "matrix", 16)? {
        let m = DMat4::from_cols_array(&std::array::from_fn(|i| f64::from(m[i])));
        let (s, r, t) = m.to_scale_rotation_translation();
        let f = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let r = r.to_array().map(|x| x as f32);
        return Ok((f(t), r, f(s)));
    }
    let t = arr(&n.translation, "translation", 3)?.map_or([0.0; 3], |v| [v[0], v[1], v[2]]);
    let r =
        arr(&n.rotation, "rotation", 4)?.map_or([0.0, 0.0, 0.0, 1.0], |v| [v[0], v[1], v[2], v[3]]);
    let s = arr(&n.scale, "scale", 3)?.map_or([1.0; 3], |v| [v[0], v[1], v[2]]);
    Ok((t, r, s))
}

/// Keyframes of one animated property of one node.
struct Track {
    times: Vec<f32>,
    values: Vec<[f32; 4]>,
}

impl Track {
    /// The value at a time: the nearest keyframe at or before it (tracks are sampled together
    /// in files made frame by frame).
    fn at(&self, t: f32) -> [f32; 4] {
        let i = self
            .times
            .partition_point(|&x| x <= t + 1e-6)
            .saturating_sub(1);
        self.values[i.min(self.values.len() - 1)]
    }
}

/// Reads a skinned animation: the first skin's joints become the skeleton and landmarks at
/// the joint centres, moved by the first animation. `external(uri, max_bytes)` reads a buffer
/// that the file names by a URI other than `data:` (see [`read_beside`]).
///
/// Everything is checked before use: indices, accessor types and component types, byte ranges,
/// the node tree (no cycles, one parent per node), and the memory the file asks for against
/// the bytes it holds ([`MEMORY_PER_BYTE`]).
pub fn read(bytes: &[u8], external: External) -> Result<Trial, TextError> {
    let (json, bin) = container(bytes)?;
    let doc: Doc =
        serde_json::from_slice(json).map_err(|e| err(format!("not a valid glTF: {e}")))?;
    if doc.asset.is_none() {
        return Err(err("not a valid glTF: no \"asset\""));
    }
    let mut budget = Budget::new(bytes.len() as u64);
    let n_nodes = doc.nodes.len();
    let skin = doc
        .skins
        .first()
        .ok_or_else(|| err("no skin: not a skeletal animation"))?;
    if skin.joints.is_empty() {
        return Err(err("the skin has no joints"));
    }
    if let Some(&j) = skin.joints.iter().find(|&&j| j >= n_nodes) {
        return Err(err(format!(
            "skin joint {j} is not a node ({n_nodes} nodes)"
        )));
    }
    let anim = doc.animations.first().ok_or_else(|| err("no animation"))?;
    let tree = node_tree(&doc, &skin.joints)?;
    let mut buffers = Buffers {
        doc: &doc,
        bin,
        external,
        loaded: HashMap::new(),
    };
    let (tracks, times) = animation_tracks(&doc, anim, &tree, &mut buffers, &mut budget)?;
    let frames = times.len();
    if frames < 2 {
        return Err(err("the animation has fewer than two keyframes"));
    }
    let dt = f64::from(times[frames - 1] - times[0]) / (frames - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(err("keyframe times do not increase"));
    }
    let nj = skin.joints.len() as u64;
    let f = frames as u64;
    budget.take(
        || format!("{nj} joints × {frames} frames"),
        nj.saturating_mul(f).saturating_mul(120),
    )?;
    budget.take(
        || format!("{} nodes × {frames} frames of transforms", tree.order.len()),
        (tree.order.len() as u64)
            .saturating_mul(f)
            .saturating_mul(16),
    )?;
    let rest: Vec<Trs> = tree
        .order
        .iter()
        .map(|&i| rest_pose(&doc.nodes[i], i))
        .collect::<Result<_, _>>()?;
    Ok(trial_of(
        &doc,
        &skin.joints,
        &tree,
        &rest,
        &tracks,
        &times,
        dt,
    ))
}

/// The nodes whose world transform the skin needs (its joints and their ancestors), parents
/// first, with every node's parent and each needed node's place in that order.
struct NodeTree {
    parent: Vec<Option<usize>>,
    needed: Vec<bool>,
    order: Vec<usize>,
    position: Vec<usize>,
}

/// The node tree checked (one parent per node, children that exist, no cycle) and ordered for
/// the skin's `joints`.
fn node_tree(doc: &Doc, joints: &[usize]) -> Result<NodeTree, TextError> {
    let n_nodes = doc.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n_nodes];
    for (i, n) in doc.nodes.iter().enumerate() {
        for &c in &n.children {
            if c >= n_nodes {
                return Err(err(format!("node {i}: child {c} is not a node")));
            }
            if c == i {
                return Err(err(format!("node {i} is its own child")));
            }
            if parent[c].replace(i).is_some() {
                return Err(err(format!(
                    "node {c} has more than one parent: the nodes are not a tree"
                )));
            }
        }
    }
    // Nodes whose world transform is needed (the joints and their ancestors), parents first.
    let mut needed = vec![false; n_nodes];
    let mut order = Vec::new();
    for &j in joints {
        let mut chain = Vec::new();
        let mut n = Some(j);
        while let Some(i) = n {
            if needed[i] {
                break;
            }
            needed[i] = true;
            chain.push(i);
            n = parent[i];
        }
        order.extend(chain.into_iter().rev());
    }
    // In a tree every parent comes before its children in `order`; a cycle breaks that.
    let mut position = vec![usize::MAX; n_nodes];
    for (k, &i) in order.iter().enumerate() {
        position[i] = k;
    }
    if order
        .iter()
        .any(|&i| parent[i].is_some_and(|p| position[p] > position[i]))
    {
        return Err(err("the node hierarchy has a cycle"));
    }
    Ok(NodeTree {
        parent,
        needed,
        order,
        position,
    })
}

/// Keyframe tracks by (node, property: 0 translation, 1 rotation, 2 scale).
type Tracks = HashMap<(usize, u8), Track>;

/// What an animation channel moves: its property (0 translation, 1 rotation, 2 scale), its
/// node, its sampler and whether that is a cubic spline; `None` for a channel that moves no
/// node's transform (morph weights, no node).
fn channel_target<'d>(
    k: usize,
    ch: &ChannelJ,
    anim: &'d AnimationJ,
    n_nodes: usize,
) -> Result<Option<(u8, usize, &'d SamplerJ, bool)>, TextError> {
    let kind: u8 = match ch.target.path.as_str() {
        "translation" => 0,
        "rotation" => 1,
        "scale" => 2,
        "weights" => return Ok(None),
        other => {
            return Err(err(format!(
                "animation channel {k}: unknown target path '{other}' (translation, rotation, scale or weights)"
            )))
        }
    };
    let Some(node) = ch.target.node else {
        return Ok(None);
    };
    if node >= n_nodes {
        return Err(err(format!(
            "animation channel {k}: node {node} is not a node"
        )));
    }
    let sampler = anim.samplers.get(ch.sampler).ok_or_else(|| {
        err(format!(
            "animation channel {k}: sampler {} does not exist",
            ch.sampler
        ))
    })?;
    let cubic = match sampler.interpolation.as_deref().unwrap_or("LINEAR") {
        "LINEAR" | "STEP" => false,
        "CUBICSPLINE" => true,
        other => {
            return Err(err(format!(
                "animation sampler {}: unknown interpolation '{other}'",
                ch.sampler
            )))
        }
    };
    Ok(Some((kind, node, sampler, cubic)))
}

/// Keyframes per needed node and property, each accessor decoded once, and the longest track's
/// times (the frames).
fn animation_tracks(
    doc: &Doc,
    anim: &AnimationJ,
    tree: &NodeTree,
    buffers: &mut Buffers,
    budget: &mut Budget,
) -> Result<(Tracks, Vec<f32>), TextError> {
    let mut decoded: HashMap<(usize, usize), std::rc::Rc<Vec<[f32; 4]>>> = HashMap::new();
    let mut tracks: Tracks = HashMap::new();
    let mut times: Vec<f32> = Vec::new();
    for (k, ch) in anim.channels.iter().enumerate() {
        let Some((kind, node, sampler, cubic)) = channel_target(k, ch, anim, doc.nodes.len())?
        else {
            continue;
        };
        if !tree.needed[node] {
            continue;
        }
        let mut get = |index: usize, width: usize, normalized: bool| {
            if let Some(v) = decoded.get(&(index, width)) {
                return Ok(std::rc::Rc::clone(v));
            }
            let v = std::rc::Rc::new(read_accessor(
                doc, buffers, budget, index, width, normalized,
            )?);
            decoded.insert((index, width), std::rc::Rc::clone(&v));
            Ok::<_, TextError>(v)
        };
        let input = get(sampler.input, 1, false)?;
        let output = get(sampler.output, if kind == 1 { 4 } else { 3 }, kind == 1)?;
        let input: Vec<f32> = input.iter().map(|v| v[0]).collect();
        if input.iter().any(|t| !t.is_finite()) || input.windows(2).any(|w| w[1] < w[0]) {
            return Err(err(format!(
                "animation sampler {}: keyframe times are not finite and increasing",
                ch.sampler
            )));
        }
        // A cubic spline stores (in-tangent, value, out-tangent) per keyframe.
        let values: Vec<[f32; 4]> = if cubic {
            output.iter().skip(1).step_by(3).copied().collect()
        } else {
            output.to_vec()
        };
        let stored = if cubic {
            values.len() * 3
        } else {
            values.len()
        };
        if values.len() != input.len() || stored != output.len() {
            return Err(err(format!(
                "animation channel {k} of node {node}: {} times, {} values",
                input.len(),
                output.len()
            )));
        }
        if input.is_empty() {
            continue;
        }
        budget.take(
            || format!("animation channel {k}"),
            (input.len() as u64).saturating_mul(20),
        )?;
        if input.len() > times.len() {
            times.clone_from(&input);
        }
        tracks.insert(
            (node, kind),
            Track {
                times: input,
                values,
            },
        );
    }
    Ok((tracks, times))
}

/// The local transform of the `k`-th needed node at time `t`: its rest pose, with what its
/// tracks animate.
fn local_at(tree: &NodeTree, rest: &[Trs], tracks: &Tracks, k: usize, t: f32) -> DAffine3 {
    let node = tree.order[k];
    let (mut tr, mut rot, mut sc) = rest[k];
    if let Some(track) = tracks.get(&(node, 0)) {
        let v = track.at(t);
        tr = [v[0], v[1], v[2]];
    }
    if let Some(track) = tracks.get(&(node, 1)) {
        rot = track.at(t);
    }
    if let Some(track) = tracks.get(&(node, 2)) {
        let v = track.at(t);
        sc = [v[0], v[1], v[2]];
    }
    let q = DQuat::from_array(rot.map(f64::from));
    let q = if q.length_squared() > 0.0 {
        q.normalize()
    } else {
        DQuat::IDENTITY
    };
    DAffine3::from_scale_rotation_translation(
        Vec3::from(sc).as_dvec3(),
        q,
        Vec3::from(tr).as_dvec3(),
    )
}

/// The trial of an animated skin: each joint's centre a marker at every keyframe time, and
/// the skeleton with its world transforms.
fn trial_of(
    doc: &Doc,
    joints: &[usize],
    tree: &NodeTree,
    rest: &[Trs],
    tracks: &Tracks,
    times: &[f32],
    dt: f64,
) -> Trial {
    let frames = times.len();
    let (parent, order, position) = (&tree.parent, &tree.order, &tree.position);
    let labels: Vec<String> = joints
        .iter()
        .map(|&n| {
            doc.nodes[n]
                .name
                .clone()
                .unwrap_or_else(|| format!("joint{n}"))
        })
        .collect();
    let mut markers = Markers::new(labels.clone(), frames);
    let mut world_from_joint = Vec::with_capacity(frames * joints.len());
    let mut world = vec![DAffine3::IDENTITY; order.len()];
    for (fi, &t) in times.iter().enumerate() {
        for k in 0..order.len() {
            let l = local_at(tree, rest, tracks, k, t);
            world[k] = match parent[order[k]] {
                Some(p) => world[position[p]] * l,
                None => l,
            };
        }
        for (j, &n) in joints.iter().enumerate() {
            let w = world[position[n]];
            markers.set(fi, j, w.translation);
            world_from_joint.push(w);
        }
    }
    let index_of: HashMap<usize, usize> = joints.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    let mut trial = Trial::empty(Format::Gltf);
    trial.point_rate_hz = crate::io::snap_rate_hz(1.0 / dt);
    trial.first_frame_time_s = f64::from(times[0]);
    trial.vertical_axis = Axis::Y;
    trial.markers = markers;
    trial.skeleton = Some(Skeleton {
        joints: joints
            .iter()
            .enumerate()
            .map(|(i, &n)| SkeletonJoint {
                name: labels[i].clone(),
                parent: parent[n].and_then(|p| index_of.get(&p).copied()),
                offset_m: Vec3::from(rest[position[n]].0).as_dvec3(),
            })
            .collect(),
        world_from_joint,
        end_sites: Vec::new(),
    });
    trial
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
    let (pos_acc, nrm_acc, idx_acc) = unit_cylinder(&mut bin);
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
            cylinder_tracks(bin, (a, b), radius, frames, scene.up)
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
    glb_container(serde_json::to_vec(&doc).unwrap_or_default(), bin.data)
}

/// A unit cylinder along +Y from 0 to 1, radius 1: its positions', normals' and indices'
/// accessors.
fn unit_cylinder(bin: &mut Bin) -> (usize, usize, usize) {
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
    (pos_acc, nrm_acc, idx_acc)
}

/// The translation, rotation and scale tracks (their accessors) of the unit cylinder stretched
/// from `a` to `b` at every frame, `radius(frame)` wide.
fn cylinder_tracks(
    bin: &mut Bin,
    (a, b): (&[DVec3], &[DVec3]),
    radius: &dyn Fn(usize) -> f64,
    frames: usize,
    up: Axis,
) -> (usize, usize, usize) {
    let mut tr = Vec::with_capacity(frames);
    let mut rot: Vec<u8> = Vec::with_capacity(frames * 16);
    let mut sc = Vec::with_capacity(frames);
    for f in 0..frames {
        let (p, q) = (
            DVec3::from_array(to_gltf(a[f], up).map(f64::from)),
            DVec3::from_array(to_gltf(b[f], up).map(f64::from)),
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
}

/// The binary glTF container of a JSON chunk and a binary chunk (its length already a multiple
/// of 4): the JSON padded with spaces.
fn glb_container(mut js: Vec<u8>, data: Vec<u8>) -> Vec<u8> {
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + data.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(js);
    out.extend((data.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(data);
    out
}
