//! Readers and writers. [`open`] picks the reader from the file's content (then its extension)
//! and returns one [`Trial`] whatever the format.

pub mod bvh;
pub mod c3d;
pub mod csv;
pub mod forceplate;
pub mod gltf;
pub mod mot;
pub mod osim;
pub mod trc;
pub mod write;

pub use write::{write_atomic, WriteError};

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::trial::{Format, Trial};

/// An error in a text format, with its 1-based line (0 when not tied to a line).
#[derive(Debug, Error, PartialEq)]
#[error("line {line}: {why}")]
pub struct TextError {
    pub line: usize,
    pub why: String,
}

#[derive(Debug, Error)]
pub enum ReadError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: C3D: {source}")]
    C3d {
        path: PathBuf,
        source: c3d::C3dError,
    },
    #[error("{path}: {format}: {source}")]
    Text {
        path: PathBuf,
        format: &'static str,
        source: TextError,
    },
    #[error("{path}: unknown format (by content and extension): locoproof reads .c3d, .trc, .mot, .sto, .bvh and .glb/.gltf")]
    UnknownFormat { path: PathBuf },
}

/// A rate computed from a rounded period (BVH `Frame Time: .0083333`, a .mot time column)
/// snapped to the nearest whole hertz when it is within 0.01 % of it.
pub fn snap_rate_hz(rate_hz: f64) -> f64 {
    let r = rate_hz.round();
    if r > 0.0 && ((rate_hz - r) / r).abs() < 1e-4 {
        r
    } else {
        rate_hz
    }
}

/// Options shared by the readers.
#[derive(Clone, Copy, Debug, Default)]
pub struct OpenOptions {
    pub c3d: c3d::ReadOptions,
}

/// Which reader fits these bytes (content first: a wrong extension still opens).
pub fn sniff(path: &Path, bytes: &[u8]) -> Option<Format> {
    let head = &bytes[..bytes.len().min(4096)];
    let text = std::str::from_utf8(head)
        .ok()
        .or_else(|| std::str::from_utf8(&head[..head.len().saturating_sub(3)]).ok());
    if let Some(t) = text {
        let t = t.trim_start_matches('\u{feff}');
        if t.trim_start().starts_with('{') && t.contains("\"asset\"") {
            return Some(Format::Gltf);
        }
        if t.starts_with("PathFileType") {
            return Some(Format::Trc);
        }
        if t.trim_start().starts_with("HIERARCHY") {
            return Some(Format::Bvh);
        }
        if t.lines()
            .any(|l| l.trim().eq_ignore_ascii_case("endheader"))
        {
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            return Some(if ext == "sto" {
                Format::Sto
            } else {
                Format::Mot
            });
        }
    }
    if bytes.starts_with(b"glTF") {
        return Some(Format::Gltf);
    }
    if bytes.len() >= 2 && bytes[1] == 0x50 {
        return Some(Format::C3d);
    }
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("c3d") => Some(Format::C3d),
        Some("trc") => Some(Format::Trc),
        Some("mot") => Some(Format::Mot),
        Some("sto") => Some(Format::Sto),
        Some("bvh") => Some(Format::Bvh),
        Some("glb") | Some("gltf") => Some(Format::Gltf),
        _ => None,
    }
}

/// Reads a trial from bytes already in memory (`path` names it in errors and picks the reader).
pub fn read_bytes(path: &Path, bytes: &[u8], opts: &OpenOptions) -> Result<Trial, ReadError> {
    let format = sniff(path, bytes).ok_or_else(|| ReadError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let text = |name: &'static str| {
        std::str::from_utf8(bytes).map_err(|e| ReadError::Text {
            path: path.to_path_buf(),
            format: name,
            source: TextError {
                line: bytes[..e.valid_up_to()]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count()
                    + 1,
                why: "not UTF-8 text".into(),
            },
        })
    };
    let wrap = |name: &'static str| {
        move |source: TextError| ReadError::Text {
            path: path.to_path_buf(),
            format: name,
            source,
        }
    };
    match format {
        Format::C3d => c3d::read(bytes, &opts.c3d).map_err(|source| ReadError::C3d {
            path: path.to_path_buf(),
            source,
        }),
        Format::Trc => trc::read(text("TRC")?).map_err(wrap("TRC")),
        Format::Bvh => bvh::read(text("BVH")?).map_err(wrap("BVH")),
        Format::Mot | Format::Sto => {
            let sides = external_loads_beside(path);
            mot::read(text("MOT")?, &sides, opts.c3d.cop_threshold_n, format).map_err(wrap("MOT"))
        }
        Format::Gltf => {
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let external = move |uri: &str| std::fs::read(dir.join(uri)).ok();
            gltf::read(bytes, &external).map_err(wrap("glTF"))
        }
    }
}

/// Opens a trial file.
pub fn open(path: &Path, opts: &OpenOptions) -> Result<Trial, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut trial = read_bytes(path, &bytes, opts)?;
    trial.path = Some(path.to_path_buf());
    Ok(trial)
}

/// Opens a trial and, for a marker file without force data, the ground reactions of a
/// `NAME_grf.mot` beside it (the OpenSim layout), or of `grf` when given.
pub fn open_with_forces(
    path: &Path,
    grf: Option<&Path>,
    opts: &OpenOptions,
) -> Result<(Trial, Option<Trial>), ReadError> {
    let trial = open(path, opts)?;
    let forces = match grf {
        Some(g) => Some(open(g, opts)?),
        None if trial.ground_reactions.is_empty() => match grf_beside(path) {
            Some(beside) => Some(open(&beside, opts)?),
            None => None,
        },
        None => None,
    };
    Ok((trial, forces))
}

/// The ground reactions OpenSim keeps beside a marker file (`NAME_grf.mot`), if that file exists.
pub fn grf_beside(path: &Path) -> Option<PathBuf> {
    let stem = path.file_stem().and_then(|s| s.to_str())?;
    let beside = path.with_file_name(format!("{stem}_grf.mot"));
    beside.is_file().then_some(beside)
}

/// Foot sides from an OpenSim ExternalLoads XML next to a .mot (`NAME.xml`), if any.
fn external_loads_beside(path: &Path) -> Vec<(String, crate::trial::Side)> {
    let xml = path.with_extension("xml");
    std::fs::read_to_string(xml)
        .map(|x| mot::external_loads_sides(&x))
        .unwrap_or_default()
}
