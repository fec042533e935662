//! Readers and writers. [`open`] picks the reader from the file's content (then its extension)
//! and returns one [`Trial`] whatever the format.

pub mod bvh;
pub mod c3d;
pub mod csv;
pub mod forceplate;
pub mod gltf;
pub mod lines;
pub mod mot;
pub mod osim;
pub mod trc;
pub mod write;

pub use write::{write_atomic, WriteError};

use std::fs;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::trial::{Format, Trial};

/// An error in a text format, with its 1-based line (0 when not tied to a line: then the
/// message does not name one).
#[derive(Debug, PartialEq)]
pub struct TextError {
    pub line: usize,
    pub why: String,
}

impl std::fmt::Display for TextError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            0 => f.write_str(&self.why),
            n => write!(f, "line {n}: {}", self.why),
        }
    }
}

impl std::error::Error for TextError {}

/// Why a trial could not be read. Each message names the file and says its cause once (the
/// cause is part of the message, not a separate `source`, so that `{e}` and `{e:#}` agree).
#[derive(Debug, Error)]
pub enum ReadError {
    #[error("{path}: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error("{path}: C3D: {cause}")]
    C3d { path: PathBuf, cause: c3d::C3dError },
    #[error("{path}: {format}: {cause}")]
    Text {
        path: PathBuf,
        format: &'static str,
        cause: TextError,
    },
    #[error("{path}: not a regular file ({kind}); locoproof reads files")]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("{path}: more than {limit} bytes read from a {kind}: refused")]
    TooLong {
        path: PathBuf,
        kind: &'static str,
        limit: u64,
    },
    #[error("{path}: unknown format (by content and extension): locoproof reads .c3d, .trc, .mot, .sto, .bvh and .glb/.gltf")]
    UnknownFormat { path: PathBuf },
}

/// Most bytes read from a stream that is not a regular file (a pipe) by a reader that needs the
/// whole file in memory (C3D, BVH, glTF): 1 GiB.
pub const MAX_STREAM_BYTES: u64 = 1 << 30;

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

/// Reads a trial from bytes already in memory (`path` names it in errors and picks the reader;
/// the files a glTF names are looked for beside `path`).
pub fn read_bytes(path: &Path, bytes: &[u8], opts: &OpenOptions) -> Result<Trial, ReadError> {
    let format = sniff(path, bytes).ok_or_else(|| ReadError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    match format {
        Format::C3d => c3d::read(bytes, &opts.c3d).map_err(|cause| ReadError::C3d {
            path: path.to_path_buf(),
            cause,
        }),
        Format::Trc => {
            trc::read_from(bytes, Some(bytes.len() as u64)).map_err(text_error(path, "TRC"))
        }
        Format::Bvh => bvh::read(text(path, bytes, "BVH")?).map_err(text_error(path, "BVH")),
        Format::Mot | Format::Sto => {
            let sides = external_loads_beside(path);
            mot::read_from(bytes, &sides, opts.c3d.cop_threshold_n, format)
                .map_err(text_error(path, "MOT"))
        }
        Format::Gltf => {
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let external = move |uri: &str, max_bytes: u64| gltf::read_beside(&dir, uri, max_bytes);
            gltf::read(bytes, &external).map_err(text_error(path, "glTF"))
        }
    }
}

fn text_error<'a>(path: &'a Path, format: &'static str) -> impl Fn(TextError) -> ReadError + 'a {
    move |cause| ReadError::Text {
        path: path.to_path_buf(),
        format,
        cause,
    }
}

fn text<'a>(path: &Path, bytes: &'a [u8], format: &'static str) -> Result<&'a str, ReadError> {
    lines::utf8(bytes, 1).map_err(text_error(path, format))
}

/// What a file that is not a regular file is, or `None` for a regular file or a pipe (which
/// are read).
fn refused_kind(meta: &fs::Metadata) -> Option<&'static str> {
    if meta.is_file() {
        return None;
    }
    if meta.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return None;
        }
        if t.is_char_device() || t.is_block_device() {
            return Some("a device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a file")
}

/// Opens a file to read: a regular file or a pipe (devices and directories are refused).
fn open_input(path: &Path) -> Result<(fs::File, fs::Metadata), ReadError> {
    let io = |cause| ReadError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let meta = fs::metadata(path).map_err(io)?;
    if let Some(kind) = refused_kind(&meta) {
        return Err(ReadError::NotRegular {
            path: path.to_path_buf(),
            kind,
        });
    }
    Ok((fs::File::open(path).map_err(io)?, meta))
}

/// Appends what is left of `file` to `bytes`, refusing more than `limit` bytes in all.
fn read_rest(
    path: &Path,
    file: &fs::File,
    bytes: &mut Vec<u8>,
    limit: u64,
    kind: &'static str,
) -> Result<(), ReadError> {
    let left = limit.saturating_sub(bytes.len() as u64);
    file.take(left + 1)
        .read_to_end(bytes)
        .map_err(|cause| ReadError::Io {
            path: path.to_path_buf(),
            cause,
        })?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLong {
            path: path.to_path_buf(),
            kind,
            limit,
        });
    }
    Ok(())
}

/// Reads a whole file that a reader needs in memory: at most `max_bytes` from a regular file
/// (its size is checked first), at most [`MAX_STREAM_BYTES`] from a pipe; devices and
/// directories are refused.
pub fn read_limited(path: &Path, max_bytes: u64) -> Result<Vec<u8>, ReadError> {
    let (file, meta) = open_input(path)?;
    let (limit, kind) = if meta.is_file() {
        (max_bytes, "file")
    } else {
        (max_bytes.min(MAX_STREAM_BYTES), "pipe")
    };
    if meta.is_file() && meta.len() > limit {
        return Err(ReadError::TooLong {
            path: path.to_path_buf(),
            kind,
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(if meta.is_file() {
        meta.len() as usize
    } else {
        0
    });
    read_rest(path, &file, &mut bytes, limit, kind)?;
    Ok(bytes)
}

/// Opens a trial file. TRC and MOT/STO text is streamed (never held whole), a C3D file is read
/// piece by piece (header and parameters, then the frames in batches); BVH and glTF files are
/// read whole. Devices and directories are refused; a pipe is read like a file.
pub fn open(path: &Path, opts: &OpenOptions) -> Result<Trial, ReadError> {
    let io = |cause| ReadError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let (mut file, meta) = open_input(path)?;
    // The head picks the reader, as for bytes in memory.
    let mut head = Vec::with_capacity(4096);
    (&mut file).take(4096).read_to_end(&mut head).map_err(io)?;
    let format = sniff(path, &head).ok_or_else(|| ReadError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let size = meta.is_file().then_some(meta.len());
    let stream = || BufReader::with_capacity(1 << 16, head.as_slice().chain(&file));
    let mut trial = match format {
        Format::Trc => trc::read_from(stream(), size).map_err(text_error(path, "TRC")),
        Format::Mot | Format::Sto => {
            let sides = external_loads_beside(path);
            mot::read_from(stream(), &sides, opts.c3d.cop_threshold_n, format)
                .map_err(text_error(path, "MOT"))
        }
        Format::C3d if meta.is_file() => {
            c3d::read_file(&file, &opts.c3d).map_err(|cause| ReadError::C3d {
                path: path.to_path_buf(),
                cause,
            })
        }
        _ => {
            let mut bytes = head.clone();
            let (limit, kind) = size.map_or((MAX_STREAM_BYTES, "pipe"), |n| (n, "file"));
            read_rest(path, &file, &mut bytes, limit, kind)?;
            read_bytes(path, &bytes, opts)
        }
    }?;
    trial.path = Some(path.to_path_buf());
    Ok(trial)
}

/// Opens one capture as one trial: the motion and the ground reactions that go with it, decided
/// here once. A file with ground reactions of its own keeps them; a marker file without takes
/// the ground reactions and plates of `grf` when given, else of the `NAME_grf.mot` beside it
/// (the OpenSim layout), and names that file in [`Trial::ground_reactions_file`]. `grf` is read
/// (and its errors said) even when the file has ground reactions of its own, which then win.
pub fn open_capture(
    path: &Path,
    grf: Option<&Path>,
    opts: &OpenOptions,
) -> Result<Trial, ReadError> {
    let mut trial = open(path, opts)?;
    let forces = match grf {
        Some(g) => Some(open(g, opts)?),
        None if trial.ground_reactions.is_empty() => match grf_beside(path) {
            Some(beside) => Some(open(&beside, opts)?),
            None => None,
        },
        None => None,
    };
    if let Some(f) = forces {
        take_forces(&mut trial, f);
    }
    Ok(trial)
}

/// A separate force file's part of the capture moved into the trial: its warnings (a
/// truncation, a refused plate), named by the file, reach every command and the window with
/// the trial; its ground reactions and their plates when the trial has none of its own (a force
/// file with no ground reaction adds none).
pub(crate) fn take_forces(trial: &mut Trial, forces: Trial) {
    let name = forces
        .path
        .as_deref()
        .and_then(Path::file_name)
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    trial
        .warnings
        .extend(forces.warnings.iter().map(|w| format!("{name}: {w}")));
    if trial.ground_reactions.is_empty() && !forces.ground_reactions.is_empty() {
        trial.ground_reactions = forces.ground_reactions;
        trial.force_plates = forces.force_plates;
        trial.ground_reactions_file = forces.path;
    } else if !forces.ground_reactions.is_empty() {
        // Never silently: the file's own plates are the ones measured with its markers.
        trial.warnings.push(format!(
            "{name}: not used, the trial has ground reactions of its own ({} plate(s))",
            trial.ground_reactions.len()
        ));
    }
}

/// The ground reactions OpenSim keeps beside a marker file (`NAME_grf.mot`), if that file exists
/// (a regular file, or a link to one: a pipe or a device of that name is not opened).
pub fn grf_beside(path: &Path) -> Option<PathBuf> {
    let mut name = path.file_stem()?.to_os_string();
    name.push("_grf.mot");
    let beside = path.with_file_name(name);
    beside.is_file().then_some(beside)
}

/// Largest glTF read to list the buffers it names beside it ([`opened_with`]): 256 MiB.
const MAX_GLTF_LISTED_BYTES: u64 = 256 << 20;

/// Every file [`open_capture`] may read for the trial at `path` (with `grf`, or the
/// `NAME_grf.mot` found beside it): the trial, the ExternalLoads XML beside it, the ground
/// reactions and their XML, and the buffers a glTF names beside it. Only regular files are
/// looked into (a pipe is never read twice). A command checks its outputs against this list and
/// what `model::pipeline::files_read_with` adds.
pub fn opened_with(path: &Path, grf: Option<&Path>) -> Vec<PathBuf> {
    let mut out = vec![path.to_path_buf(), path.with_extension("xml")];
    if let Some(g) = grf.map(Path::to_path_buf).or_else(|| grf_beside(path)) {
        out.push(g.with_extension("xml"));
        out.push(g);
    }
    if fs::metadata(path).is_ok_and(|m| m.is_file()) {
        let head = fs::File::open(path).and_then(|f| {
            let mut head = Vec::with_capacity(4096);
            f.take(4096).read_to_end(&mut head).map(|_| head)
        });
        if let Ok(head) = head {
            if sniff(path, &head) == Some(Format::Gltf) {
                if let Ok(bytes) = read_limited(path, MAX_GLTF_LISTED_BYTES) {
                    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                    out.extend(gltf::buffer_files(&dir, &bytes));
                }
            }
        }
    }
    out
}

/// Largest ExternalLoads XML read beside a .mot: 16 MiB (real ones are a few kilobytes).
pub const MAX_EXTERNAL_LOADS_BYTES: u64 = 16 << 20;

/// The forces of an OpenSim ExternalLoads XML next to a .mot (`NAME.xml`), if any (a regular
/// file of at most [`MAX_EXTERNAL_LOADS_BYTES`]; only its `ExternalForce` elements are read,
/// never the data files it names).
fn external_loads_beside(path: &Path) -> Vec<mot::ExternalForce> {
    let xml = path.with_extension("xml");
    if !xml.is_file() {
        return Vec::new();
    }
    read_limited(&xml, MAX_EXTERNAL_LOADS_BYTES)
        .ok()
        .and_then(|b| String::from_utf8(b).ok())
        .map(|x| mot::external_loads(x.trim_start_matches('\u{feff}')))
        .unwrap_or_default()
}
