//! A small C3D writer for tests (Intel processor), so that cases the real files lack — events,
//! integer storage, (0,0,0) gaps, force-plate types 1, 3 and 4 — can be built with known answers.
#![allow(dead_code)]

pub enum Value {
    Chars(Vec<String>),
    Ints(Vec<i16>, Vec<u8>),
    Floats(Vec<f32>, Vec<u8>),
}

pub struct C3dSpec {
    pub rate_hz: f32,
    pub first_frame: u16,
    pub labels: Vec<String>,
    /// `points[frame][marker]`, in mm; NaN → invalid (residual −1).
    pub points: Vec<Vec<[f32; 3]>>,
    pub analog_per_frame: usize,
    /// `analog[channel][sample]`, raw values (before scale/offset).
    pub analog: Vec<Vec<f32>>,
    pub integer: bool,
    pub point_scale: f32,
    pub extra: Vec<(&'static str, &'static str, Value)>,
}

fn push_param(out: &mut Vec<u8>, gid: i8, name: &str, v: &Value) {
    let start = out.len();
    out.push(name.len() as u8);
    out.push(gid as u8);
    out.extend(name.as_bytes());
    let off_at = out.len();
    out.extend([0, 0]);
    match v {
        Value::Chars(strings) => {
            out.push((-1i8) as u8);
            let w = strings.iter().map(|s| s.len()).max().unwrap_or(0).max(1);
            if strings.len() == 1 {
                out.push(1);
                out.push(w as u8);
            } else {
                out.push(2);
                out.push(w as u8);
                out.push(strings.len() as u8);
            }
            for s in strings {
                let mut b = s.as_bytes().to_vec();
                b.resize(w, b' ');
                out.extend(b);
            }
        }
        Value::Ints(vals, dims) => {
            out.push(2);
            out.push(dims.len() as u8);
            out.extend(dims);
            for x in vals {
                out.extend(x.to_le_bytes());
            }
        }
        Value::Floats(vals, dims) => {
            out.push(4);
            out.push(dims.len() as u8);
            out.extend(dims);
            for x in vals {
                out.extend(x.to_le_bytes());
            }
        }
    }
    out.push(0); // description length
    let next = (out.len() - off_at) as i16;
    out[off_at..off_at + 2].copy_from_slice(&next.to_le_bytes());
    let _ = start;
}

pub fn write(spec: &C3dSpec) -> Vec<u8> {
    let frames = spec.points.len();
    let n_points = spec.labels.len();
    let n_analog = spec.analog.len();
    let scale = if spec.integer {
        spec.point_scale
    } else {
        -spec.point_scale.abs()
    };
    let mut groups: Vec<&str> = vec!["POINT", "ANALOG"];
    for (g, _, _) in &spec.extra {
        if !groups.contains(g) {
            groups.push(g);
        }
    }
    let mut params: Vec<(&str, String, Value)> = vec![
        (
            "POINT",
            "USED".into(),
            Value::Ints(vec![n_points as i16], vec![]),
        ),
        (
            "POINT",
            "RATE".into(),
            Value::Floats(vec![spec.rate_hz], vec![]),
        ),
        ("POINT", "SCALE".into(), Value::Floats(vec![scale], vec![])),
        (
            "POINT",
            "FRAMES".into(),
            Value::Ints(vec![frames as i16], vec![]),
        ),
        ("POINT", "UNITS".into(), Value::Chars(vec!["mm".into()])),
        ("POINT", "LABELS".into(), Value::Chars(spec.labels.clone())),
        (
            "ANALOG",
            "USED".into(),
            Value::Ints(vec![n_analog as i16], vec![]),
        ),
        (
            "ANALOG",
            "RATE".into(),
            Value::Floats(vec![spec.rate_hz * spec.analog_per_frame as f32], vec![]),
        ),
    ];
    // An extra parameter of the same GROUP:NAME replaces the default one.
    params.retain(|(g, n, _)| !spec.extra.iter().any(|(eg, en, _)| eg == g && en == n));
    for (g, n, v) in &spec.extra {
        let v = match v {
            Value::Chars(s) => Value::Chars(s.clone()),
            Value::Ints(a, d) => Value::Ints(a.clone(), d.clone()),
            Value::Floats(a, d) => Value::Floats(a.clone(), d.clone()),
        };
        params.push((g, n.to_string(), v));
    }
    let mut ps = vec![0u8, 0x50, 0, 84];
    for (i, g) in groups.iter().enumerate() {
        let id = -(i as i8 + 1);
        ps.push(g.len() as u8);
        ps.push(id as u8);
        ps.extend(g.as_bytes());
        ps.extend(3i16.to_le_bytes());
        ps.push(0);
    }
    for (g, n, v) in &params {
        let gid = groups.iter().position(|x| x == g).unwrap() as i8 + 1;
        push_param(&mut ps, gid, n, v);
    }
    // Terminating record.
    ps.extend([0, 0, 0, 0]);
    let blocks = ps.len().div_ceil(512);
    ps[2] = blocks as u8;
    ps.resize(blocks * 512, 0);

    let data_block = 2 + blocks;
    let mut header = vec![0u8; 512];
    header[0] = 2;
    header[1] = 0x50;
    let w = |h: &mut Vec<u8>, at: usize, v: u16| h[at..at + 2].copy_from_slice(&v.to_le_bytes());
    w(&mut header, 2, n_points as u16);
    w(&mut header, 4, (n_analog * spec.analog_per_frame) as u16);
    w(&mut header, 6, spec.first_frame);
    // 16 bits: a longer trial's count wraps (a test sets what it needs).
    w(
        &mut header,
        8,
        (u32::from(spec.first_frame) + frames as u32 - 1) as u16,
    );
    header[12..16].copy_from_slice(&scale.to_le_bytes());
    w(&mut header, 16, data_block as u16);
    w(&mut header, 18, spec.analog_per_frame as u16);
    header[20..24].copy_from_slice(&spec.rate_hz.to_le_bytes());

    let mut data = Vec::new();
    for f in 0..frames {
        for m in 0..n_points {
            let p = spec.points[f][m];
            let invalid = p.iter().any(|v| v.is_nan());
            if spec.integer {
                for v in p {
                    let q = if invalid {
                        0
                    } else {
                        (v / spec.point_scale).round() as i16
                    };
                    data.extend(q.to_le_bytes());
                }
                data.extend((if invalid { -1i16 } else { 0 }).to_le_bytes());
            } else {
                for v in p {
                    data.extend((if invalid { 0.0f32 } else { v }).to_le_bytes());
                }
                data.extend((if invalid { -1.0f32 } else { 0.0 }).to_le_bytes());
            }
        }
        for s in 0..spec.analog_per_frame {
            for ch in &spec.analog {
                let v = ch[f * spec.analog_per_frame + s];
                if spec.integer {
                    data.extend((v as i16).to_le_bytes());
                } else {
                    data.extend(v.to_le_bytes());
                }
            }
        }
    }
    data.resize(data.len().div_ceil(512) * 512, 0);
    let mut out = header;
    out.extend(ps);
    out.extend(data);
    out
}

/// A test data file: `tests/data/NAME`, else the embedded sample in `assets/samples/NAME`.
pub fn data(name: &str) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = root.join("tests/data").join(name);
    if p.exists() {
        p
    } else {
        root.join("assets/samples").join(name)
    }
}

/// A file of `../shared/data` (beside the clone in the CI).
pub fn open_shared(name: &str) -> locoproof::trial::Trial {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(name);
    locoproof::io::open(&p, &locoproof::io::OpenOptions::default()).unwrap()
}

/// The shank clusters' markers of an OpenSim gait2354 set renamed `R.Shank.1`–`3`: the
/// gait2354 preset (which comes before the clusters when it fits) then does not fit.
pub fn rename_shanks(t: &mut locoproof::trial::Trial) {
    for l in t.markers.labels.iter_mut() {
        for (from, to) in [
            (".Shank.Upper", ".Shank.1"),
            (".Shank.Front", ".Shank.2"),
            (".Shank.Rear", ".Shank.3"),
        ] {
            if let Some(side) = l.strip_suffix(from) {
                *l = format!("{side}{to}");
            }
        }
    }
}

/// subject01's markers above the pelvis (OpenSim's gait2354 set: trunk, arms, head), which a
/// lab that put on the legs' and pelvis' only would not have.
pub const SUBJECT01_UPPER_BODY: [&str; 14] = [
    "Sternum",
    "R.Acromium",
    "L.Acromium",
    "R.Bicep",
    "L.Bicep",
    "R.Elbow",
    "L.Elbow",
    "R.Wrist.Med",
    "R.Wrist.Lat",
    "L.Wrist.Med",
    "L.Wrist.Lat",
    "R.Temple",
    "L.Temple",
    "Top.Head",
];

/// `t` with the markers labelled `gone` renamed to labels no set reads (`unused_LABEL`), as if
/// the lab had not put them on; how many were renamed.
pub fn without_markers(t: &mut locoproof::trial::Trial, gone: &[&str]) -> usize {
    let mut renamed = 0;
    for l in t.markers.labels.iter_mut() {
        if gone.contains(&l.as_str()) {
            *l = format!("unused_{l}");
            renamed += 1;
        }
    }
    renamed
}
