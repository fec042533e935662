//! C3D reader: header, parameter section (kept raw, with types and dimensions), points, analog,
//! events and force-platform geometry.
//!
//! Written for locoproof rather than built on the `c3dio` crate: tried on real files, c3dio
//! decodes points and analog correctly but drops event times, trusts header counts over
//! parameters, flags valid float-file markers as invalid, and removes the parameters it parses
//! (so events and calibration matrices cannot be recovered around it). See ARCHITECTURE.md.
//!
//! Every count read from the file is checked against the bytes that exist before anything is
//! allocated from it, and every error says where (byte offset, `GROUP:NAME`, frame). A plate
//! that reads an analog channel an earlier plate reads is refused as a duplicate (with a
//! warning), so the plates' ground reactions are at most one per 6 analog channels and their
//! memory is bounded by the analog bytes read (255 plates on the same 6 channels asked for
//! hundreds of bytes per byte of file). A trial longer than the header's 16-bit frame count
//! without TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD (as ezc3d writes one) is read to the end of
//! its data, with a warning.
//!
//! Format reference: the C3D User Guide (c3d.org), sections "The C3D header", "The parameter
//! section", "3D point data" and "Force platform" (types 1–4).

use std::collections::HashMap;

use glam::DVec3;
use thiserror::Error;

use crate::trial::{Analog, Axis, Event, ForcePlate, Format, Markers, Side, Subject, Trial};

#[derive(Debug, Error, PartialEq)]
pub enum C3dError {
    #[error(
        "file is {len} bytes: a C3D file has at least a 512-byte header and one parameter block"
    )]
    TooShort { len: usize },
    #[error("byte 1 is {found:#04x}, not the C3D key 0x50: not a C3D file")]
    NotC3d { found: u8 },
    #[error("the header puts the parameter section at block {block}, but the file has {blocks} blocks of 512 bytes")]
    ParameterBlockOutOfRange { block: usize, blocks: usize },
    #[error(
        "unknown processor type {code} at byte {offset} (expected 84 Intel, 85 DEC or 86 MIPS)"
    )]
    UnknownProcessor { code: u8, offset: usize },
    #[error("parameter section is damaged at byte {offset}: {why}")]
    BadParameter { offset: usize, why: String },
    #[error("parameter {param}: {why}")]
    BadValue { param: String, why: String },
    #[error("header: {why}")]
    BadHeader { why: String },
    #[error("data section starts at block {block} (byte {offset}), inside the header or parameter section ending at byte {param_end}")]
    DataOverlapsParameters {
        block: usize,
        offset: usize,
        param_end: usize,
    },
    #[error("cannot read {len} bytes at byte {offset}: {why}")]
    Io {
        offset: u64,
        len: usize,
        why: String,
    },
    #[error("file is truncated: {frames} frames of {frame_bytes} bytes from byte {data_offset} need {needed} bytes, but the file has {len} (only {complete} complete frames)")]
    Truncated {
        frames: usize,
        frame_bytes: usize,
        data_offset: usize,
        needed: usize,
        len: usize,
        complete: usize,
    },
}

/// How numbers are encoded (parameter block byte 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes(b),
            _ => u16::from_le_bytes(b),
        }
    }
    fn i16(self, b: [u8; 2]) -> i16 {
        self.u16(b) as i16
    }
    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => {
                // VAX F-float: 16-bit words swapped, exponent bias 128 vs 127 and an implied
                // 0.1f mantissa: reorder to IEEE little-endian, then divide by 4.
                if b[1] & 0x7f == 0 && b[0] & 0x80 == 0 {
                    return 0.0;
                }
                f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0
            }
        }
    }
}

/// A parameter's values as stored.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamData {
    Char(Vec<u8>),
    Byte(Vec<u8>),
    Int(Vec<i16>),
    Float(Vec<f32>),
}

/// One parameter, kept raw with its type and dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub group: String,
    pub name: String,
    pub dims: Vec<usize>,
    pub data: ParamData,
    /// Byte offset of the record in the file, for error messages.
    pub offset: usize,
    /// The parameter's description as stored (vendors write a unit there: `Height (mm)`).
    pub description: String,
}

impl Param {
    pub fn key(&self) -> String {
        format!("{}:{}", self.group, self.name)
    }
    /// Numeric values as f64 (bytes unsigned, integers signed).
    pub fn floats(&self) -> Vec<f64> {
        match &self.data {
            ParamData::Char(_) => Vec::new(),
            ParamData::Byte(v) => v.iter().map(|&x| f64::from(x)).collect(),
            ParamData::Int(v) => v.iter().map(|&x| f64::from(x)).collect(),
            ParamData::Float(v) => v.iter().map(|&x| f64::from(x)).collect(),
        }
    }
    /// Integer values; negative 16-bit integers are read as unsigned (counts above 32767 are
    /// stored that way), floats are rounded.
    pub fn counts(&self) -> Vec<i64> {
        match &self.data {
            ParamData::Char(_) => Vec::new(),
            ParamData::Byte(v) => v.iter().map(|&x| i64::from(x)).collect(),
            ParamData::Int(v) => v.iter().map(|&x| i64::from(x as u16)).collect(),
            ParamData::Float(v) => v.iter().map(|&x| x.round() as i64).collect(),
        }
    }
    /// Signed integer values (channel offsets, indices).
    pub fn ints(&self) -> Vec<i64> {
        match &self.data {
            ParamData::Int(v) => v.iter().map(|&x| i64::from(x)).collect(),
            _ => self.counts(),
        }
    }
    /// Character arrays split along the first dimension, trailing blanks removed.
    pub fn strings(&self) -> Vec<String> {
        let ParamData::Char(bytes) = &self.data else {
            return Vec::new();
        };
        let width = self.dims.first().copied().unwrap_or(bytes.len()).max(1);
        if self.dims.len() <= 1 {
            return vec![clean(bytes)];
        }
        bytes.chunks(width).map(clean).collect()
    }
    pub fn first_float(&self) -> Option<f64> {
        self.floats().first().copied()
    }
}

fn clean(b: &[u8]) -> String {
    let s: String = b
        .iter()
        .map(|&c| {
            if c.is_ascii_graphic() || c == b' ' {
                c as char
            } else {
                ' '
            }
        })
        .collect();
    s.trim().to_string()
}

/// The parameter section, looked up by `GROUP:NAME` (case-insensitive).
#[derive(Clone, Debug, Default)]
pub struct Parameters {
    pub params: Vec<Param>,
    index: HashMap<String, usize>,
}

impl Parameters {
    pub fn get(&self, group: &str, name: &str) -> Option<&Param> {
        let key = format!(
            "{}:{}",
            group.to_ascii_uppercase(),
            name.to_ascii_uppercase()
        );
        self.index.get(&key).map(|&i| &self.params[i])
    }
    fn insert(&mut self, p: Param) {
        let key = p.key().to_ascii_uppercase();
        // The first definition wins; a repeat is kept in `params` but not indexed.
        self.index.entry(key).or_insert(self.params.len());
        self.params.push(p);
    }
    fn strings(&self, group: &str, name: &str) -> Vec<String> {
        self.get(group, name)
            .map(Param::strings)
            .unwrap_or_default()
    }
    /// A label list with its continuation parameters (`LABELS2`, `LABELS3`, …).
    fn label_list(&self, group: &str, name: &str) -> Vec<String> {
        let mut out = self.strings(group, name);
        for k in 2..100 {
            match self.get(group, &format!("{name}{k}")) {
                Some(p) => out.extend(p.strings()),
                None => break,
            }
        }
        out
    }
}

/// The raw content of a C3D file: header values, parameters, processor.
#[derive(Clone, Debug)]
pub struct C3dFile {
    pub processor: Processor,
    pub parameters: Parameters,
    pub header: Header,
}

#[derive(Clone, Debug, Default)]
pub struct Header {
    pub parameter_block: usize,
    pub points: usize,
    pub analog_per_frame: usize,
    pub first_frame: usize,
    pub last_frame: usize,
    pub scale: f32,
    pub data_block: usize,
    pub analog_samples_per_frame: usize,
    pub rate_hz: f32,
    pub events: Vec<(String, f32)>,
}

struct Bytes<'a> {
    b: &'a [u8],
    p: Processor,
}

impl Bytes<'_> {
    fn u8(&self, at: usize) -> Option<u8> {
        self.b.get(at).copied()
    }
    fn u16(&self, at: usize) -> Option<u16> {
        let s = self.b.get(at..at + 2)?;
        Some(self.p.u16([s[0], s[1]]))
    }
    fn i16(&self, at: usize) -> Option<i16> {
        let s = self.b.get(at..at + 2)?;
        Some(self.p.i16([s[0], s[1]]))
    }
    fn f32(&self, at: usize) -> Option<f32> {
        let s = self.b.get(at..at + 4)?;
        Some(self.p.f32([s[0], s[1], s[2], s[3]]))
    }
}

/// Where the bytes of a C3D file come from: memory, or a file read piece by piece (so that a
/// long trial is never held whole beside what is read from it).
pub trait Source {
    /// The file's length in bytes.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Fills `buf` with the bytes from `offset` (the caller stays within `len`).
    fn read_at(&mut self, offset: usize, buf: &mut [u8]) -> std::io::Result<()>;
}

impl Source for &[u8] {
    fn len(&self) -> usize {
        <[u8]>::len(self)
    }
    fn read_at(&mut self, offset: usize, buf: &mut [u8]) -> std::io::Result<()> {
        let s = self
            .get(offset..offset + buf.len())
            .ok_or(std::io::ErrorKind::UnexpectedEof)?;
        buf.copy_from_slice(s);
        Ok(())
    }
}

/// A file and its length (taken once, when the reading starts).
pub struct FileSource<'a> {
    file: &'a std::fs::File,
    len: usize,
}

impl<'a> FileSource<'a> {
    pub fn new(file: &'a std::fs::File) -> std::io::Result<FileSource<'a>> {
        let len = usize::try_from(file.metadata()?.len()).unwrap_or(usize::MAX);
        Ok(FileSource { file, len })
    }
}

impl Source for FileSource<'_> {
    fn len(&self) -> usize {
        self.len
    }
    fn read_at(&mut self, offset: usize, buf: &mut [u8]) -> std::io::Result<()> {
        use std::io::{Read, Seek, SeekFrom};
        let mut f = self.file;
        f.seek(SeekFrom::Start(offset as u64))?;
        f.read_exact(buf)
    }
}

fn read_range(src: &mut dyn Source, offset: usize, buf: &mut [u8]) -> Result<(), C3dError> {
    src.read_at(offset, buf).map_err(|e| C3dError::Io {
        offset: offset as u64,
        len: buf.len(),
        why: e.to_string(),
    })
}

/// Parses the header and the parameter section.
pub fn parse_structure(bytes: &[u8]) -> Result<C3dFile, C3dError> {
    parse_structure_in(bytes, bytes.len())
}

/// The header and parameter section read from a source: the first blocks (header and the
/// parameter section's first block wherever byte 0 puts it), then up to the section's end.
fn parse_structure_from(src: &mut dyn Source) -> Result<(C3dFile, Vec<u8>), C3dError> {
    let len = src.len();
    if len < 1024 {
        return Err(C3dError::TooShort { len });
    }
    // Byte 0 is a block number (at most 255): the first parameter block is within 256 blocks.
    let mut prefix = vec![0u8; len.min(256 * 512)];
    read_range(src, 0, &mut prefix)?;
    let (_, end) = parameter_section_end(&prefix, len)?;
    if end > prefix.len() {
        let have = prefix.len();
        prefix.resize(end, 0);
        read_range(src, have, &mut prefix[have..])?;
    }
    let file = parse_structure_in(&prefix, len)?;
    Ok((file, prefix))
}

/// Checks the header's key and the parameter block's place and processor, and returns the
/// processor and where the parameter section ends. `bytes` holds at least the first 256 blocks
/// (or the whole file) of a file of `len` bytes.
fn parameter_section_end(bytes: &[u8], len: usize) -> Result<(Processor, usize), C3dError> {
    if len < 1024 || bytes.len() < 1024 {
        return Err(C3dError::TooShort { len });
    }
    if bytes[1] != 0x50 {
        return Err(C3dError::NotC3d { found: bytes[1] });
    }
    let blocks = len / 512;
    let parameter_block = bytes[0] as usize;
    if parameter_block < 2 || parameter_block > blocks {
        return Err(C3dError::ParameterBlockOutOfRange {
            block: parameter_block,
            blocks,
        });
    }
    let pstart = (parameter_block - 1) * 512;
    let proc_offset = pstart + 3;
    let processor = match bytes.get(proc_offset) {
        Some(84) => Processor::Intel,
        Some(85) => Processor::Dec,
        Some(86) => Processor::Mips,
        code => {
            return Err(C3dError::UnknownProcessor {
                code: code.copied().unwrap_or(0),
                offset: proc_offset,
            })
        }
    };
    let r = Bytes {
        b: bytes,
        p: processor,
    };
    let n_blocks = bytes[pstart + 2] as usize;
    // The section ends at the data section if that follows it, else after its stated blocks,
    // never past the file.
    let data_offset = (r.u16(16).unwrap_or(0) as usize).saturating_sub(1) * 512;
    let mut pend = pstart + n_blocks.max(1) * 512;
    if data_offset > pstart {
        pend = pend.max(data_offset.min(len));
    }
    Ok((processor, pend.min(len)))
}

/// [`parse_structure`] on the first bytes of a file of `len` bytes (they reach the end of the
/// parameter section).
fn parse_structure_in(bytes: &[u8], len: usize) -> Result<C3dFile, C3dError> {
    let (processor, pend) = parameter_section_end(bytes, len)?;
    let pend = pend.min(bytes.len());
    let parameter_block = bytes[0] as usize;
    let pstart = (parameter_block - 1) * 512;
    let r = Bytes {
        b: bytes,
        p: processor,
    };
    let h16 = |at| r.u16(at).unwrap_or(0) as usize;
    let mut header = Header {
        parameter_block,
        points: h16(2),
        analog_per_frame: h16(4),
        first_frame: h16(6),
        last_frame: h16(8),
        scale: r.f32(12).unwrap_or(0.0),
        data_block: h16(16),
        analog_samples_per_frame: h16(18),
        rate_hz: r.f32(20).unwrap_or(0.0),
        events: Vec::new(),
    };
    // Header events (at most 18): times at byte 304, labels at byte 396 when word 150 = 12345.
    let n_events = h16(300);
    if h16(298) == 12345 && n_events > 0 {
        for i in 0..n_events.min(18) {
            let t = r.f32(304 + 4 * i).unwrap_or(0.0);
            let label = clean(&bytes[396 + 4 * i..400 + 4 * i]);
            header.events.push((label, t));
        }
    }
    let parameters = parse_parameters(&r, pstart + 4, pend)?;
    Ok(C3dFile {
        processor,
        parameters,
        header,
    })
}

/// The parameter record at `pos` named `name`, from its type byte at `after_offset`: its
/// dimensions, data and description, each checked against the section's `end`.
fn parameter_record(
    r: &Bytes,
    pos: usize,
    name: String,
    after_offset: usize,
    end: usize,
) -> Result<Param, C3dError> {
    let bad = |offset: usize, why: &str| C3dError::BadParameter {
        offset,
        why: why.to_string(),
    };
    let t = r
        .u8(after_offset)
        .ok_or_else(|| bad(after_offset, "type missing"))? as i8;
    let nd = r
        .u8(after_offset + 1)
        .ok_or_else(|| bad(after_offset, "dimension count missing"))? as usize;
    let dims_at = after_offset + 2;
    if dims_at + nd > end {
        return Err(bad(
            dims_at,
            &format!("parameter {name}: dimensions run past the section end"),
        ));
    }
    let dims: Vec<usize> = r.b[dims_at..dims_at + nd]
        .iter()
        .map(|&d| d as usize)
        .collect();
    let count = dims
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| {
            bad(
                dims_at,
                &format!("parameter {name}: dimensions {dims:?} overflow"),
            )
        })?;
    let width = match t {
        -1 | 1 => 1usize,
        2 => 2,
        4 => 4,
        _ => {
            return Err(bad(
                after_offset,
                &format!("parameter {name}: unknown data type {t}"),
            ));
        }
    };
    let data_at = dims_at + nd;
    // Saturating: a product that overflows runs past the section end all the same.
    let data_len = count.saturating_mul(width);
    if data_at.saturating_add(data_len).saturating_add(1) > end {
        return Err(bad(
                data_at,
                &format!("parameter {name}: {count} values of {width} bytes run past the section end at byte {end}"),
            ));
    }
    let s = &r.b[data_at..data_at + data_len];
    let data = match t {
        -1 => ParamData::Char(s.to_vec()),
        1 => ParamData::Byte(s.to_vec()),
        2 => ParamData::Int(s.chunks_exact(2).map(|c| r.p.i16([c[0], c[1]])).collect()),
        _ => ParamData::Float(
            s.chunks_exact(4)
                .map(|c| r.p.f32([c[0], c[1], c[2], c[3]]))
                .collect(),
        ),
    };
    let desc_at = data_at + data_len;
    let desc_len = r.u8(desc_at).unwrap_or(0) as usize;
    if desc_at + 1 + desc_len > end {
        return Err(bad(
            desc_at,
            &format!("parameter {name}: description runs past the section end"),
        ));
    }
    Ok(Param {
        group: String::new(),
        name,
        dims,
        data,
        offset: pos,
        description: clean(&r.b[desc_at + 1..desc_at + 1 + desc_len]),
    })
}

fn parse_parameters(r: &Bytes, start: usize, end: usize) -> Result<Parameters, C3dError> {
    let bad = |offset: usize, why: &str| C3dError::BadParameter {
        offset,
        why: why.to_string(),
    };
    // Keyed by the id's magnitude: group records carry −id, and −(−128) does not fit an i8.
    let mut groups: HashMap<u8, String> = HashMap::new();
    let mut raw: Vec<(i8, Param)> = Vec::new();
    let mut pos = start;
    while pos + 2 <= end {
        let name_len = r.u8(pos).unwrap_or(0) as i8;
        let id = r.u8(pos + 1).unwrap_or(0) as i8;
        if name_len == 0 || id == 0 {
            break;
        }
        let n = name_len.unsigned_abs() as usize;
        let name_end = pos + 2 + n;
        if name_end + 2 > end {
            return Err(bad(
                pos,
                "a name runs past the end of the parameter section",
            ));
        }
        let name = clean(&r.b[pos + 2..name_end]).to_ascii_uppercase();
        let next_rel = r.i16(name_end).unwrap_or(0);
        let after_offset = name_end + 2;
        if id < 0 {
            let desc_len = r
                .u8(after_offset)
                .ok_or_else(|| bad(after_offset, "group description missing"))?
                as usize;
            if after_offset + 1 + desc_len > end {
                return Err(bad(
                    after_offset,
                    &format!("group {name}: description runs past the section end"),
                ));
            }
            groups.entry(id.unsigned_abs()).or_insert(name);
        } else {
            raw.push((id, parameter_record(r, pos, name, after_offset, end)?));
        }
        if next_rel == 0 {
            break;
        }
        let next = after_offset as i64 - 2 + i64::from(next_rel);
        if next <= pos as i64 {
            return Err(bad(
                name_end,
                &format!("offset to the next record ({next_rel}) points backwards"),
            ));
        }
        pos = next as usize;
    }
    let mut params = Parameters::default();
    for (id, mut p) in raw {
        p.group = groups
            .get(&id.unsigned_abs())
            .cloned()
            .unwrap_or_else(|| format!("GROUP{id}"));
        params.insert(p);
    }
    Ok(params)
}

/// Options for reading: the force plates' (see [`crate::io::forceplate`]).
pub use crate::io::forceplate::PlateOptions as ReadOptions;

fn length_scale(units: &str) -> f64 {
    match units.trim().to_ascii_lowercase().as_str() {
        "m" => 1.0,
        "cm" => 0.01,
        "dm" => 0.1,
        "in" | "inch" => 0.0254,
        _ => 0.001, // "mm" and unset: the C3D default
    }
}

/// Reads a whole C3D file, in memory, into a [`Trial`].
pub fn read(bytes: &[u8], opts: &ReadOptions) -> Result<Trial, C3dError> {
    let mut src = bytes;
    read_from(&mut src, opts)
}

/// Reads a C3D file from the disk into a [`Trial`]: the header and parameter section, then
/// the frames in batches of about [`BATCH_BYTES`], so that only the trial and one batch are in
/// memory, never the file.
pub fn read_file(file: &std::fs::File, opts: &ReadOptions) -> Result<Trial, C3dError> {
    let mut src = FileSource::new(file).map_err(|e| C3dError::Io {
        offset: 0,
        len: 0,
        why: e.to_string(),
    })?;
    read_from(&mut src, opts)
}

/// Bytes of frames decoded at once.
pub const BATCH_BYTES: usize = 4 << 20;

/// Reads a C3D file from a [`Source`].
pub fn read_from(src: &mut dyn Source, opts: &ReadOptions) -> Result<Trial, C3dError> {
    let (file, _) = parse_structure_from(src)?;
    let ps = &file.parameters;
    let mut trial = Trial::empty(Format::C3d);
    let layout = layout(src, &file, &mut trial.warnings)?;
    let unit = length_scale(
        &ps.strings("POINT", "UNITS")
            .first()
            .cloned()
            .unwrap_or_default(),
    );
    let (markers, analog_raw) = read_frames(src, &file, &layout, unit)?;
    let rate = layout.rate_hz;
    trial.point_rate_hz = rate;
    trial.first_frame_time_s = (layout.first_frame - 1) as f64 / rate;
    trial.markers = markers;
    trial.analog = scaled_analog(ps, &layout, analog_raw);
    trial.events = events(&file, rate, layout.first_frame);
    trial.subject = subject(ps, &mut trial.warnings);
    trial.force_plates = force_plates(ps, unit, trial.analog.as_ref(), &mut trial.warnings);
    let (vertical, why) = vertical_axis(ps, &trial.force_plates);
    trial.vertical_axis = vertical;
    trial.warnings.extend(why);
    let (reactions, notes) = crate::io::forceplate::checked_reactions(&trial, opts);
    trial.ground_reactions = reactions;
    trial.warnings.extend(notes);
    Ok(trial)
}

/// Where the frames are and how they are stored, from the parameters (first) and the header,
/// checked against the file's length.
struct Layout {
    n_points: usize,
    rate_hz: f64,
    /// POINT:SCALE: negative for float storage, else the integers' scale.
    scale: f64,
    float_storage: bool,
    first_frame: usize,
    frames: usize,
    n_analog: usize,
    /// Analog samples per channel and frame.
    spf: usize,
    /// Bytes of one stored number (2 or 4), of one frame, and where the frames start.
    word: usize,
    frame_bytes: usize,
    data_offset: usize,
}

fn bad_value(param: &str, why: String) -> C3dError {
    C3dError::BadValue {
        param: param.to_string(),
        why,
    }
}

/// The frames' layout: points, rate and scale; the frame span; the analog channels; the data
/// section's place and size (frames past a 16-bit count read from the data's length).
fn layout(
    src: &mut dyn Source,
    file: &C3dFile,
    warnings: &mut Vec<String>,
) -> Result<Layout, C3dError> {
    let (ps, h) = (&file.parameters, &file.header);
    let (n_points, rate, scale) = point_layout(ps, h, warnings)?;
    let float_storage = scale < 0.0;
    let (first_frame, mut frames, count_at_16_bits) = frame_span(ps, h, warnings)?;
    let (n_analog, spf) = analog_layout(ps, h, rate, warnings)?;
    let len = src.len();
    // The data section.
    let data_block = match ps
        .get("POINT", "DATA_START")
        .and_then(|p| p.counts().first().copied())
    {
        Some(b @ 1..=0xffff) => b as usize,
        None | Some(0) => h.data_block,
        Some(b) => {
            return Err(bad_value(
                "POINT:DATA_START",
                format!("{b} is not a block number (1 to 65535)"),
            ))
        }
    };
    let param_end = (h.parameter_block - 1) * 512 + 512;
    let data_offset = data_block.saturating_sub(1) * 512;
    if data_block <= h.parameter_block || data_offset < param_end {
        return Err(C3dError::DataOverlapsParameters {
            block: data_block,
            offset: data_offset,
            param_end,
        });
    }
    let word = if float_storage { 4usize } else { 2 };
    let frame_words = n_points
        .checked_mul(4)
        .and_then(|w| spf.checked_mul(n_analog).and_then(|a| w.checked_add(a)));
    let frame_bytes = frame_words
        .and_then(|w| w.checked_mul(word))
        .ok_or_else(|| C3dError::BadHeader {
            why: format!(
                "{n_points} points and {n_analog}×{spf} analog samples per frame overflow"
            ),
        })?;
    let needed = frame_bytes
        .checked_mul(frames)
        .and_then(|n| n.checked_add(data_offset));
    let available = len.saturating_sub(data_offset);
    let complete = available.checked_div(frame_bytes).unwrap_or(frames);
    if count_at_16_bits && frame_bytes > 0 && complete > frames {
        let past = frames_past_16_bit_count(src, data_offset, frame_bytes, frames, complete)?;
        if past > 0 {
            warnings.push(format!(
                "the header counts {frames} frames (its 16-bit ceiling) and the file has no TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD, but its data hold {past} more complete frames: {} frames read",
                frames + past
            ));
            frames += past;
        }
    }
    match needed {
        Some(n) if n <= len => {}
        _ => {
            return Err(C3dError::Truncated {
                frames,
                frame_bytes,
                data_offset,
                needed: needed.unwrap_or(usize::MAX),
                len,
                complete,
            })
        }
    }
    Ok(Layout {
        n_points,
        rate_hz: rate,
        scale,
        float_storage,
        first_frame,
        frames,
        n_analog,
        spf,
        word,
        frame_bytes,
        data_offset,
    })
}

/// The number of points (POINT:USED, else the header's), the point rate and POINT:SCALE.
fn point_layout(
    ps: &Parameters,
    h: &Header,
    warnings: &mut Vec<String>,
) -> Result<(usize, f64, f64), C3dError> {
    // Counts: parameters first (the header's words are 16-bit and often stale), header second.
    let n_points = match ps.get("POINT", "USED") {
        Some(p) => *p
            .counts()
            .first()
            .ok_or_else(|| bad_value("POINT:USED", "no value".into()))? as usize,
        None => h.points,
    };
    if n_points != h.points {
        warnings.push(format!(
            "header says {} points, POINT:USED says {n_points}: using POINT:USED",
            h.points
        ));
    }
    let rate = ps
        .get("POINT", "RATE")
        .and_then(Param::first_float)
        .unwrap_or(f64::from(h.rate_hz));
    if !(rate.is_finite() && rate > 0.0 && rate < 1.0e6) {
        return Err(bad_value(
            "POINT:RATE",
            format!("point rate {rate} Hz is not usable"),
        ));
    }
    let scale = ps
        .get("POINT", "SCALE")
        .and_then(Param::first_float)
        .unwrap_or(f64::from(h.scale));
    if !scale.is_finite() {
        return Err(bad_value("POINT:SCALE", format!("{scale} is not a number")));
    }
    Ok((n_points, rate, scale))
}

/// The first frame's number, the frame count (TRIAL fields or POINT:FRAMES past the 16-bit
/// header words), and whether that count is only the 16-bit one.
fn frame_span(
    ps: &Parameters,
    h: &Header,
    warnings: &mut Vec<String>,
) -> Result<(usize, usize, bool), C3dError> {
    if h.last_frame < h.first_frame {
        return Err(C3dError::BadHeader {
            why: format!(
                "first frame {} is after last frame {}",
                h.first_frame, h.last_frame
            ),
        });
    }
    let mut first_frame = h.first_frame.max(1);
    let mut frames = h.last_frame - h.first_frame + 1;
    // Whether the count is only the 16-bit one (no TRIAL fields nor POINT:FRAMES above it):
    // then frames past it are counted from the data's length (below).
    let mut count_at_16_bits = h.last_frame == 0xffff;
    // Long trials overflow the 16-bit header words.
    if let (Some(s), Some(e)) = (
        ps.get("TRIAL", "ACTUAL_START_FIELD"),
        ps.get("TRIAL", "ACTUAL_END_FIELD"),
    ) {
        // Two 16-bit words, low first; values outside 0..=65535 (stored as floats) are not
        // frame numbers.
        let word = |p: &Param| -> Option<u64> {
            let v = p.counts();
            let w = |i: usize| {
                u64::try_from(v.get(i).copied().unwrap_or(0))
                    .ok()
                    .filter(|&x| x <= 0xffff)
            };
            Some(w(0)? + w(1)? * 65536)
        };
        match (word(s), word(e)) {
            (Some(s), Some(e)) => {
                count_at_16_bits = false;
                if e >= s && s > 0 && e - s + 1 > frames as u64 && (e - s + 1) < (1 << 31) {
                    first_frame = s as usize;
                    frames = (e - s + 1) as usize;
                }
            }
            _ => warnings.push(
                "TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD are not pairs of 16-bit words: ignored"
                    .into(),
            ),
        }
    } else if let Some(p) = ps.get("POINT", "FRAMES") {
        if let Some(f) = p.counts().first().and_then(|&f| usize::try_from(f).ok()) {
            // Bounded as the TRIAL fields are: a frame of no bytes is not checked by the size.
            if f > frames && h.last_frame == 65535 && f < (1 << 31) {
                frames = f;
                count_at_16_bits = false;
            }
        }
    }
    Ok((first_frame, frames, count_at_16_bits))
}

/// The analog channels (ANALOG:USED, at most 65535) and their samples per frame.
fn analog_layout(
    ps: &Parameters,
    h: &Header,
    rate: f64,
    warnings: &mut Vec<String>,
) -> Result<(usize, usize), C3dError> {
    // At most 65535 (a 16-bit count): with no samples per frame nothing else bounds it.
    let n_analog = match ps.get("ANALOG", "USED") {
        Some(p) => {
            let n = p.counts().first().copied().unwrap_or(0);
            usize::try_from(n)
                .ok()
                .filter(|&n| n <= 0xffff)
                .ok_or_else(|| {
                    bad_value(
                        "ANALOG:USED",
                        format!("{n} is not a channel count (0 to 65535)"),
                    )
                })?
        }
        None => 0,
    };
    let analog_rate_param = ps.get("ANALOG", "RATE").and_then(Param::first_float);
    let spf = if n_analog == 0 {
        0
    } else {
        let from_rate = analog_rate_param.map(|a| (a / rate).round() as usize);
        let from_header = if h.analog_per_frame > 0 && h.analog_per_frame.is_multiple_of(n_analog) {
            Some(h.analog_per_frame / n_analog)
        } else {
            None
        };
        match (from_rate, from_header) {
            (Some(a), Some(b)) if a != b => {
                warnings.push(format!(
                    "header gives {b} analog samples per frame, ANALOG:RATE/POINT:RATE gives {a}: using {a}"
                ));
                a
            }
            (Some(a), _) => a,
            (None, Some(b)) => b,
            (None, None) => h.analog_samples_per_frame,
        }
    };
    Ok((n_analog, spf))
}

/// The frames read in batches of about [`BATCH_BYTES`]: the markers (metres, NaN where a
/// point is invalid) and each analog channel's raw samples.
fn read_frames(
    src: &mut dyn Source,
    file: &C3dFile,
    l: &Layout,
    unit: f64,
) -> Result<(Markers, Vec<Vec<f64>>), C3dError> {
    let (n_points, n_analog, spf, word) = (l.n_points, l.n_analog, l.spf, l.word);
    let (frames, frame_bytes, float_storage) = (l.frames, l.frame_bytes, l.float_storage);
    let mut labels = file.parameters.label_list("POINT", "LABELS");
    labels.truncate(n_points);
    for i in labels.len()..n_points {
        labels.push(format!("POINT{}", i + 1));
    }
    let mut markers = Markers::new(labels, frames);
    let point_scale = l.scale.abs();
    let mut analog_raw: Vec<Vec<f64>> = vec![Vec::with_capacity(frames * spf); n_analog];
    // A frame of no bytes (no points, no analog samples) has nothing to read.
    let frames_to_read = if frame_bytes == 0 { 0 } else { frames };
    let batch = (BATCH_BYTES / frame_bytes.max(1)).clamp(1, frames_to_read.max(1));
    let mut buf = vec![0u8; batch.min(frames_to_read) * frame_bytes];
    let mut f0 = 0;
    while f0 < frames_to_read {
        let k = batch.min(frames_to_read - f0);
        let chunk = &mut buf[..k * frame_bytes];
        read_range(src, l.data_offset + f0 * frame_bytes, chunk)?;
        let r = Bytes {
            b: chunk,
            p: file.processor,
        };
        let read_value = |at: usize| -> f64 {
            if float_storage {
                f64::from(r.f32(at).unwrap_or(f32::NAN))
            } else {
                f64::from(r.i16(at).unwrap_or(0))
            }
        };
        for i in 0..k {
            let base = i * frame_bytes;
            for m in 0..n_points {
                let at = base + m * 4 * word;
                let (x, y, z) = (
                    read_value(at),
                    read_value(at + word),
                    read_value(at + 2 * word),
                );
                let residual = if float_storage {
                    f64::from(r.f32(at + 3 * word).unwrap_or(-1.0))
                } else {
                    f64::from(r.i16(at + 3 * word).unwrap_or(-1))
                };
                let valid = residual >= 0.0 && !(x == 0.0 && y == 0.0 && z == 0.0);
                let p = if valid {
                    let s = if float_storage { 1.0 } else { point_scale };
                    DVec3::new(x, y, z) * (s * unit)
                } else {
                    DVec3::NAN
                };
                markers.set(f0 + i, m, if p.is_finite() { p } else { DVec3::NAN });
            }
            let abase = base + n_points * 4 * word;
            for s in 0..spf {
                for (c, ch) in analog_raw.iter_mut().enumerate() {
                    let at = abase + (s * n_analog + c) * word;
                    ch.push(read_value(at));
                }
            }
        }
        f0 += k;
    }
    Ok((markers, analog_raw))
}

/// The analog channels scaled, (raw − OFFSET) × SCALE × GEN_SCALE, with their labels and
/// units; `None` without channels.
fn scaled_analog(ps: &Parameters, l: &Layout, mut analog_raw: Vec<Vec<f64>>) -> Option<Analog> {
    let n_analog = l.n_analog;
    if n_analog == 0 {
        return None;
    }
    let gen = ps
        .get("ANALOG", "GEN_SCALE")
        .and_then(Param::first_float)
        .unwrap_or(1.0);
    let scales = ps
        .get("ANALOG", "SCALE")
        .map(Param::floats)
        .unwrap_or_default();
    let offsets = ps
        .get("ANALOG", "OFFSET")
        .map(Param::ints)
        .unwrap_or_default();
    let unsigned = ps
        .strings("ANALOG", "FORMAT")
        .first()
        .is_some_and(|f| f.eq_ignore_ascii_case("UNSIGNED"));
    // The converter's counts, where the file says its bits (ANALOG:BITS, 8 to 24).
    let counts = ps
        .get("ANALOG", "BITS")
        .and_then(Param::first_float)
        .filter(|b| (8.0..=24.0).contains(b))
        .map(|b| {
            let span = 2f64.powi(b as i32);
            if unsigned {
                [0.0, span - 1.0]
            } else {
                [-span / 2.0, span / 2.0 - 1.0]
            }
        });
    let mut rails = Vec::with_capacity(analog_raw.len());
    for (c, ch) in analog_raw.iter_mut().enumerate() {
        let sc = scales.get(c).copied().unwrap_or(1.0) * gen;
        let off = offsets.get(c).copied().unwrap_or(0) as f64;
        rails.push(counts.map(|[lo, hi]| {
            let (a, b) = ((lo - off) * sc, (hi - off) * sc);
            [a.min(b), a.max(b)]
        }));
        for v in ch.iter_mut() {
            let raw = if unsigned && !l.float_storage && *v < 0.0 {
                *v + 65536.0
            } else {
                *v
            };
            *v = (raw - off) * sc;
        }
    }
    let mut alabels = ps.label_list("ANALOG", "LABELS");
    alabels.truncate(n_analog);
    for i in alabels.len()..n_analog {
        alabels.push(format!("ANALOG{}", i + 1));
    }
    let mut units = ps.label_list("ANALOG", "UNITS");
    units.resize(n_analog, String::new());
    Some(Analog {
        rate_hz: l.spf as f64 * l.rate_hz,
        labels: alabels,
        units,
        samples: analog_raw,
        rails,
    })
}

/// The vertical axis from POINT:Y_SCREEN ("+Z", "+Y" …). Without it, the lab axis the force
/// plates' normals lie along (within 18°; plates lie on the floor), said in a warning when it
/// is not Z; else Z.
/// Frames past a 16-bit header count of `frames`, from the data's length (`complete` whole
/// frames fit in the file), as a writer that stores no TRIAL fields leaves a long trial (ezc3d).
/// The last block's padding is not frames: none when the bytes past the count are less than a
/// block, and trailing frames of zero bytes inside the file's last 512 bytes are dropped.
fn frames_past_16_bit_count(
    src: &mut dyn Source,
    data_offset: usize,
    frame_bytes: usize,
    frames: usize,
    complete: usize,
) -> Result<usize, C3dError> {
    let len = src.len();
    let beyond = len - data_offset - frames * frame_bytes;
    if beyond < 512 {
        return Ok(0);
    }
    let mut end = complete;
    let mut buf = vec![0u8; frame_bytes];
    while end > frames {
        let at = data_offset + (end - 1) * frame_bytes;
        if at + 512 < len {
            break;
        }
        read_range(src, at, &mut buf)?;
        if buf.iter().any(|&b| b != 0) {
            break;
        }
        end -= 1;
    }
    Ok(end - frames)
}

fn vertical_axis(ps: &Parameters, plates: &[ForcePlate]) -> (Axis, Option<String>) {
    let y = ps
        .strings("POINT", "Y_SCREEN")
        .first()
        .cloned()
        .unwrap_or_default();
    match y
        .trim()
        .trim_start_matches(['+', '-'])
        .to_ascii_uppercase()
        .as_str()
    {
        "X" => return (Axis::X, None),
        "Y" => return (Axis::Y, None),
        "Z" => return (Axis::Z, None),
        _ => {}
    }
    let along = |p: &ForcePlate| {
        let n = p.lab_from_plate().z_axis;
        [Axis::X, Axis::Y, Axis::Z]
            .into_iter()
            .find(|a| n[a.index()].abs() > 0.95)
    };
    let axes: Vec<Option<Axis>> = plates.iter().map(along).collect();
    match axes.first() {
        Some(Some(a)) if *a != Axis::Z && axes.iter().all(|x| x == &Some(*a)) => (
            *a,
            Some(format!(
                "no POINT:Y_SCREEN: the vertical axis is {a:?}, the force plates' normal"
            )),
        ),
        _ => (Axis::Z, None),
    }
}

fn events(file: &C3dFile, rate: f64, first_frame: usize) -> Vec<Event> {
    let ps = &file.parameters;
    let mut out = Vec::new();
    // Saturating: a huge event time (or ±inf) gives an extreme frame, not an overflow.
    let to_frame = |t: f64| ((t * rate).round() as i64).saturating_sub(first_frame as i64 - 1);
    let used = ps
        .get("EVENT", "USED")
        .and_then(|p| p.counts().first().copied())
        .unwrap_or(0)
        .max(0) as usize;
    if let Some(times) = ps.get("EVENT", "TIMES") {
        let t = times.floats();
        let labels = ps.label_list("EVENT", "LABELS");
        let contexts = ps.label_list("EVENT", "CONTEXTS");
        let n = used.min(t.len() / 2);
        for i in 0..n {
            let time_s = t[2 * i] * 60.0 + t[2 * i + 1];
            let label = labels.get(i).cloned().unwrap_or_default();
            let context = contexts
                .get(i)
                .map(|c| Side::parse(c))
                .unwrap_or(Side::General);
            out.push(Event {
                label,
                context,
                time_s,
                frame: to_frame(time_s),
            });
        }
    }
    if out.is_empty() {
        for (label, t) in &file.header.events {
            let time_s = f64::from(*t);
            out.push(Event {
                label: label.clone(),
                context: Side::General,
                time_s,
                frame: to_frame(time_s),
            });
        }
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    out
}

/// Heights a person can have, m: a value read outside is a warning and the height is estimated.
pub const PLAUSIBLE_HEIGHT_M: (f64, f64) = (0.4, 2.5);
/// Body masses a person can have, kg.
pub const PLAUSIBLE_MASS_KG: (f64, f64) = (2.0, 300.0);

/// The unit a file states for a subject parameter: a sibling parameter (`HEIGHT_UNITS`,
/// `HEIGHTUNIT`, `UNITS_HEIGHT`, or the group's `UNITS` when it is one string), else a unit
/// word in the parameter's description (`Height (mm)`, `mass in lb`). Lower case.
fn stated_unit(ps: &Parameters, p: &Param, known: &[&str]) -> Option<String> {
    let n = &p.name;
    let sibling = [
        format!("{n}_UNITS"),
        format!("{n}_UNIT"),
        format!("{n}UNITS"),
        format!("{n}UNIT"),
        format!("UNITS_{n}"),
        format!("UNIT_{n}"),
    ]
    .into_iter()
    .find_map(|k| ps.get(&p.group, &k))
    .and_then(|u| u.strings().first().cloned());
    let group_units = ps
        .get(&p.group, "UNITS")
        .map(Param::strings)
        .filter(|v| v.len() == 1)
        .and_then(|v| v.into_iter().next());
    let words = |t: &str| -> Option<String> {
        t.to_ascii_lowercase()
            .split(|c: char| !c.is_ascii_alphabetic())
            .find(|w| known.contains(w))
            .map(str::to_string)
    };
    sibling
        .or(group_units)
        .and_then(|u| words(&u))
        .or_else(|| words(&p.description))
}

/// A subject's height in metres from the value stored and its unit: the stated unit when it
/// makes a person's height, else the magnitude (a person is 0.4–2.5 m, 40–250 cm or
/// 400–2500 mm tall; Vicon writes mm, other systems cm or m), with a warning when the file's
/// stated unit is overruled (some write `UNITS=mm` beside a height in metres). A value that is
/// no person's height in any unit is a warning naming it, and `None`.
fn height_from(
    value: f64,
    unit: Option<&str>,
    key: &str,
    warnings: &mut Vec<String>,
) -> Option<f64> {
    let (lo, hi) = PLAUSIBLE_HEIGHT_M;
    // As stored (C3D floats are f32): 1.63, not 1.6299999952316284.
    let shown = value as f32;
    let plausible = |h: f64| (lo..=hi).contains(&h);
    let stated = match unit {
        Some("m" | "meter" | "meters" | "metre" | "metres") => Some(1.0),
        Some("cm") => Some(0.01),
        Some("mm") => Some(0.001),
        Some("in" | "inch" | "inches") => Some(0.0254),
        Some("ft" | "feet") => Some(0.3048),
        _ => None,
    };
    if let Some(h) = stated.map(|s| value * s).filter(|h| plausible(*h)) {
        return Some(h);
    }
    let by_size = [(1.0, "m"), (0.01, "cm"), (0.001, "mm")]
        .into_iter()
        .find(|(s, _)| plausible(value * s));
    match (by_size, unit) {
        (Some((s, u)), Some(said)) if stated.is_some() => {
            warnings.push(format!(
                "{key} is {shown} and the file says {said}: no person's height in {said}; read as {u} by its size ({:.3} m)",
                value * s
            ));
            Some(value * s)
        }
        (Some((s, _)), _) => Some(value * s),
        (None, _) => {
            warnings.push(format!(
                "{key} is {shown}{}: no person's height (0.4–2.5 m); the height is estimated",
                unit.map(|u| format!(" {u}")).unwrap_or_default()
            ));
            None
        }
    }
}

/// A subject's mass in kilograms from the value stored and its unit (kg unless the file says
/// lb or g); outside 2–300 kg a warning naming the value, and `None`.
fn mass_from(value: f64, unit: Option<&str>, key: &str, warnings: &mut Vec<String>) -> Option<f64> {
    let shown = value as f32;
    let scale = match unit {
        Some("lb" | "lbs" | "pound" | "pounds") => 0.453_592_37,
        Some("g") => 0.001,
        _ => 1.0,
    };
    let m = Some(value * scale).filter(|m| (PLAUSIBLE_MASS_KG.0..=PLAUSIBLE_MASS_KG.1).contains(m));
    if m.is_none() {
        warnings.push(format!(
            "{key} is {shown}{}: no person's mass (2–300 kg); the mass is estimated",
            unit.map(|u| format!(" {u}")).unwrap_or_default()
        ));
    }
    m
}

fn subject(ps: &Parameters, warnings: &mut Vec<String>) -> Subject {
    let num = |g: &str, n: &str| {
        ps.get(g, n)
            .and_then(Param::first_float)
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    let first = |keys: &[(&str, &str)]| {
        keys.iter().find_map(|(g, n)| {
            let p = ps.get(g, n)?;
            let v = p.first_float().filter(|v| v.is_finite() && *v > 0.0)?;
            Some((p, v))
        })
    };
    let mass_kg = first(&[
        ("PROCESSING", "Bodymass"),
        ("PROCESSING", "$bodymass"),
        ("SUBJECTS", "MASS"),
        ("SUBJECT", "WEIGHT"),
        ("SUBJECT", "MASS"),
    ])
    .and_then(|(p, v)| {
        let unit = stated_unit(ps, p, &["kg", "g", "lb", "lbs", "pound", "pounds"]);
        mass_from(v, unit.as_deref(), &p.key(), warnings)
    });
    let height_m = first(&[
        ("PROCESSING", "Height"),
        ("SUBJECTS", "HEIGHT"),
        ("SUBJECT", "HEIGHT"),
    ])
    .and_then(|(p, v)| {
        let unit = stated_unit(
            ps,
            p,
            &[
                "m", "meter", "meters", "metre", "metres", "cm", "mm", "in", "inch", "inches",
                "ft", "feet",
            ],
        );
        height_from(v, unit.as_deref(), &p.key(), warnings)
    });
    // Plug-in Gait's subject measurements, in mm.
    let mm = |n: &str| num("PROCESSING", n).map(|v| v / 1000.0);
    let mean2 = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => Some((a + b) / 2.0),
        (a, b) => a.or(b),
    };
    let knee_width_m = mean2(mm("RKneeWidth"), mm("LKneeWidth"));
    let ankle_width_m = mean2(mm("RAnkleWidth"), mm("LAnkleWidth"));
    let marker_diameter_m =
        mm("MarkerDiameter").or_else(|| num("SEG", "MARKER_DIAMETER").map(|v| v / 1000.0));
    let sex = ps
        .get("PROCESSING", "Gender")
        .or_else(|| ps.get("PROCESSING", "Sex"))
        .or_else(|| ps.get("SUBJECTS", "SEX"))
        .and_then(|p| p.strings().first().cloned())
        .and_then(|s| match s.to_ascii_lowercase().chars().next() {
            Some('m') => Some(crate::trial::Sex::Male),
            Some('f') => Some(crate::trial::Sex::Female),
            _ => None,
        });
    Subject {
        mass_kg,
        height_m,
        sex,
        knee_width_m,
        ankle_width_m,
        marker_diameter_m,
    }
}

fn force_plates(
    ps: &Parameters,
    unit: f64,
    analog: Option<&Analog>,
    warnings: &mut Vec<String>,
) -> Vec<ForcePlate> {
    let used = ps
        .get("FORCE_PLATFORM", "USED")
        .and_then(|p| p.counts().first().copied())
        .unwrap_or(0)
        .max(0) as usize;
    if used == 0 {
        return Vec::new();
    }
    let Some(analog) = analog else {
        warnings.push(format!(
            "FORCE_PLATFORM:USED is {used} but the file has no analog channels: plates skipped"
        ));
        return Vec::new();
    };
    let types = ps
        .get("FORCE_PLATFORM", "TYPE")
        .map(Param::counts)
        .unwrap_or_default();
    let corners = ps
        .get("FORCE_PLATFORM", "CORNERS")
        .map(Param::floats)
        .unwrap_or_default();
    let origins = ps
        .get("FORCE_PLATFORM", "ORIGIN")
        .map(Param::floats)
        .unwrap_or_default();
    let Some(channel_param) = ps.get("FORCE_PLATFORM", "CHANNEL") else {
        warnings.push("FORCE_PLATFORM:CHANNEL is missing: force plates skipped".into());
        return Vec::new();
    };
    let channels = channel_param.ints();
    let rows = channel_param.dims.first().copied().unwrap_or(6).max(1);
    let cal = ps.get("FORCE_PLATFORM", "CAL_MATRIX");
    let zero_frames = zero_frames(ps);
    // USED is not checked against the file's size: plates without a TYPE entry are skipped
    // together rather than one by one.
    if used > types.len() {
        warnings.push(format!(
            "FORCE_PLATFORM:USED is {used} but FORCE_PLATFORM:TYPE has {} entries: plates {} to {used} skipped",
            types.len(),
            types.len() + 1
        ));
    }
    let mut out = Vec::new();
    // Which plate reads each analog channel: a plate reading a channel an earlier plate reads is
    // refused as a duplicate, so that the plates' ground reactions (7 numbers per sample) are at
    // most one per 6 analog channels, bounded by the analog data read.
    let mut reader_of: Vec<Option<usize>> = vec![None; analog.samples.len()];
    let mut duplicates: Vec<(usize, usize)> = Vec::new();
    for (k, &t) in types.iter().enumerate().take(used) {
        let n = k + 1;
        let plate_type = t as u16;
        let n_channels = match plate_type {
            1 | 2 | 4 => 6,
            3 => 8,
            other => {
                warnings.push(format!(
                    "force plate {n}: type {other} is not supported (types 1–4 are): skipped"
                ));
                continue;
            }
        };
        let Some((corners_m, origin_m)) = plate_geometry(k, &corners, &origins, unit) else {
            warnings.push(format!(
                "force plate {n}: FORCE_PLATFORM:CORNERS has no entry: skipped"
            ));
            continue;
        };
        if rows < n_channels || channels.len() < rows * n {
            warnings.push(format!(
                "force plate {n}: FORCE_PLATFORM:CHANNEL lists fewer than {n_channels} channels: skipped"
            ));
            continue;
        }
        let chans: Vec<i64> = channels[k * rows..k * rows + n_channels].to_vec();
        if let Some(bad) = chans
            .iter()
            .find(|&&c| c < 1 || c as usize > analog.samples.len())
        {
            warnings.push(format!(
                "force plate {n}: FORCE_PLATFORM:CHANNEL names analog channel {bad}, but there are {}: skipped",
                analog.samples.len()
            ));
            continue;
        }
        let chans: Vec<usize> = chans.iter().map(|&c| c as usize - 1).collect();
        if let Some(earlier) = chans.iter().find_map(|&c| reader_of[c]) {
            duplicates.push((n, earlier));
            continue;
        }
        for &c in &chans {
            reader_of[c] = Some(n);
        }
        let cal_matrix = (plate_type == 4).then(|| calibration(cal, k, warnings));
        let (moment_to_nm, length_to_m) = plate_units(plate_type, &chans, analog, unit);
        out.push(ForcePlate {
            plate_type,
            corners_m,
            origin_m,
            channels: chans,
            cal_matrix,
            moment_to_nm,
            length_to_m,
            zero_frames,
        });
    }
    if let Some(&(first, earlier)) = duplicates.first() {
        warnings.push(format!(
            "{} force plate(s) read analog channels an earlier plate reads (plate {first} those of plate {earlier}): skipped as duplicates",
            duplicates.len()
        ));
    }
    out
}

/// FORCE_PLATFORM:ZERO as a frame range (first ≥ 1, last ≥ first), if it is one.
fn zero_frames(ps: &Parameters) -> Option<(usize, usize)> {
    let zero = ps
        .get("FORCE_PLATFORM", "ZERO")
        .map(Param::counts)
        .unwrap_or_default();
    if zero.len() >= 2 && zero[0] >= 1 && zero[1] >= zero[0] {
        Some((zero[0] as usize, zero[1] as usize))
    } else {
        None
    }
}

/// Plate `k`'s corners and origin in metres (the origin zero when ORIGIN has no entry for it);
/// `None` when CORNERS has none.
fn plate_geometry(
    k: usize,
    corners: &[f64],
    origins: &[f64],
    unit: f64,
) -> Option<([DVec3; 4], DVec3)> {
    let n = k + 1;
    if corners.len() < 12 * n {
        return None;
    }
    let c = |i: usize| {
        let b = k * 12 + i * 3;
        DVec3::new(corners[b], corners[b + 1], corners[b + 2]) * unit
    };
    let origin_m = if origins.len() >= 3 * n {
        DVec3::new(origins[3 * k], origins[3 * k + 1], origins[3 * k + 2]) * unit
    } else {
        DVec3::ZERO
    };
    Some(([c(0), c(1), c(2), c(3)], origin_m))
}

/// A type-4 plate's calibration matrix (plate `k`'s 6×6 block of CAL_MATRIX, stored
/// column-major), else the identity with a warning.
fn calibration(cal: Option<&Param>, k: usize, warnings: &mut Vec<String>) -> [[f64; 6]; 6] {
    let n = k + 1;
    let m = cal.and_then(|p| {
        let v = p.floats();
        let dims_ok = p.dims.len() >= 2 && p.dims[0] == 6 && p.dims[1] == 6;
        (dims_ok && v.len() >= 36 * n).then(|| {
            let mut m = [[0.0; 6]; 6];
            // Stored column-major: the first index runs fastest.
            for (i, row) in m.iter_mut().enumerate() {
                for (j, cell) in row.iter_mut().enumerate() {
                    *cell = v[k * 36 + j * 6 + i];
                }
            }
            m
        })
    });
    if m.is_none() {
        warnings.push(format!(
            "force plate {n}: type 4 without a usable FORCE_PLATFORM:CAL_MATRIX: identity used"
        ));
    }
    m.unwrap_or_else(|| {
        let mut id = [[0.0; 6]; 6];
        for (i, row) in id.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        id
    })
}

/// A plate's moments' scale to N·m and its COP channels' to metres, from its channels' units.
fn plate_units(plate_type: u16, chans: &[usize], analog: &Analog, unit: f64) -> (f64, f64) {
    // Moments are in force × length units of the channel (N·mm on most systems).
    // Type 1: Fx Fy Fz COPx COPy Tz; types 2 and 4: Fx Fy Fz Mx My Mz; type 3 has only
    // forces (its moments are built from ORIGIN, already in metres).
    let moment_channel = if plate_type == 1 { 5 } else { 3 };
    let moment_unit = analog
        .units
        .get(chans[moment_channel])
        .cloned()
        .unwrap_or_default();
    let moment_to_nm = if plate_type == 3 {
        1.0
    } else {
        moment_unit_scale(&moment_unit, unit)
    };
    let cop_unit = analog.units.get(chans[3]).cloned().unwrap_or_default();
    let length_to_m = if cop_unit.trim().is_empty() {
        unit
    } else {
        length_scale(&cop_unit)
    };
    (moment_to_nm, length_to_m)
}

fn moment_unit_scale(units: &str, point_unit: f64) -> f64 {
    let u = units
        .trim()
        .to_ascii_lowercase()
        .replace(['.', '*', ' ', '·'], "");
    if u.contains("nmm") {
        0.001
    } else if u == "nm" {
        1.0
    } else {
        point_unit
    }
}

/// A parameter's type, dimensions and data, as [`write_points`] writes it.
type WrittenParam = (i8, Vec<u8>, Vec<u8>);

/// The parameter section of the groups POINT, ANALOG and TRIAL holding `params` (group id,
/// name, value), padded to whole blocks; `None` past 255 blocks.
fn parameter_section(params: &[(u8, String, WrittenParam)]) -> Option<Vec<u8>> {
    let mut ps = vec![0u8, 0x50, 0, 84];
    for (id, g) in ["POINT", "ANALOG", "TRIAL"].iter().enumerate() {
        ps.extend([g.len() as u8, (-(id as i8 + 1)) as u8]);
        ps.extend(g.as_bytes());
        ps.extend(3i16.to_le_bytes());
        ps.push(0);
    }
    for (gid, name, (t, dims, data)) in params {
        ps.extend([name.len() as u8, *gid]);
        ps.extend(name.as_bytes());
        let next = (2 + 2 + dims.len() + data.len() + 1) as i16;
        ps.extend(next.to_le_bytes());
        ps.extend([*t as u8, dims.len() as u8]);
        ps.extend(dims);
        ps.extend(data);
        ps.push(0);
    }
    ps.extend([0, 0, 0, 0]);
    let blocks = ps.len().div_ceil(512);
    if blocks > 255 {
        return None;
    }
    ps[2] = blocks as u8;
    ps.resize(blocks * 512, 0);
    Some(ps)
}

/// Writes the markers of a trial as a C3D file (Intel, float storage, millimetres; no analog,
/// no plates): the header, the POINT group (labels in `LABELS`, `LABELS2`, … of at most 255),
/// `TRIAL:ACTUAL_START_FIELD`/`ACTUAL_END_FIELD` for more than 65535 frames, then the frames.
/// Missing samples are written with a residual of −1. Streams the frames into `out`.
pub fn write_points(trial: &Trial, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let m = &trial.markers;
    let n_points = m.count();
    let frames = m.frames;
    let too_many = |what: &str| std::io::Error::other(format!("C3D cannot store {what}"));
    if n_points > 0x7fff {
        return Err(too_many("more than 32767 markers"));
    }
    if frames == 0 || frames > u32::MAX as usize {
        return Err(too_many("0 frames or more than 2^32 frames"));
    }
    let rate = trial.point_rate_hz as f32;
    let first_frame = (trial.first_frame_time_s * trial.point_rate_hz)
        .round()
        .max(0.0) as u64
        + 1;
    // The parameters as (group, name, value).
    type Value = WrittenParam;
    let chars = |strings: &[&str]| -> Value {
        let w = strings
            .iter()
            .map(|s| s.len())
            .max()
            .unwrap_or(1)
            .clamp(1, 255);
        let mut data = Vec::new();
        for s in strings {
            let mut b: Vec<u8> = s.bytes().take(w).collect();
            b.resize(w, b' ');
            data.extend(b);
        }
        let dims = if strings.len() == 1 {
            vec![w as u8]
        } else {
            vec![w as u8, strings.len() as u8]
        };
        (-1, dims, data)
    };
    let int = |v: &[u16]| -> Value {
        let dims = if v.len() == 1 {
            vec![]
        } else {
            vec![v.len() as u8]
        };
        (2, dims, v.iter().flat_map(|x| x.to_le_bytes()).collect())
    };
    let float = |v: f32| -> Value { (4, vec![], v.to_le_bytes().to_vec()) };
    let up = match trial.vertical_axis {
        Axis::X => "+X",
        Axis::Y => "+Y",
        Axis::Z => "+Z",
    };
    let mut params: Vec<(u8, String, Value)> = vec![
        (1, "USED".into(), int(&[n_points as u16])),
        (1, "RATE".into(), float(rate)),
        (1, "SCALE".into(), float(-0.1)),
        (1, "FRAMES".into(), int(&[frames.min(0xffff) as u16])),
        (1, "UNITS".into(), chars(&["mm"])),
        (1, "Y_SCREEN".into(), chars(&[up])),
        (2, "USED".into(), int(&[0])),
    ];
    let labels: Vec<&str> = m.labels.iter().map(String::as_str).collect();
    for (k, chunk) in labels.chunks(255).enumerate() {
        let name = if k == 0 {
            "LABELS".to_string()
        } else {
            format!("LABELS{}", k + 1)
        };
        params.push((1, name, chars(chunk)));
    }
    let last_frame = first_frame + frames as u64 - 1;
    if last_frame > 0xffff {
        let words = |f: u64| [(f & 0xffff) as u16, (f >> 16) as u16];
        params.push((3, "ACTUAL_START_FIELD".into(), int(&words(first_frame))));
        params.push((3, "ACTUAL_END_FIELD".into(), int(&words(last_frame))));
    }
    let ps = parameter_section(&params)
        .ok_or_else(|| too_many("a parameter section of more than 255 blocks (too many labels)"))?;
    let blocks = ps.len() / 512;
    let data_block = 2 + blocks;
    let mut header = vec![0u8; 512];
    header[0] = 2;
    header[1] = 0x50;
    let mut word = |at: usize, v: u16| header[at..at + 2].copy_from_slice(&v.to_le_bytes());
    word(2, n_points as u16);
    word(6, first_frame.min(0xffff) as u16);
    word(8, last_frame.min(0xffff) as u16);
    word(10, 10);
    word(16, data_block as u16);
    header[12..16].copy_from_slice(&(-0.1f32).to_le_bytes());
    header[20..24].copy_from_slice(&rate.to_le_bytes());
    out.write_all(&header)?;
    out.write_all(&ps)?;
    let to_mm = length_scale("mm");
    let mut frame = Vec::with_capacity(n_points * 16);
    let mut written = 0usize;
    for f in 0..frames {
        frame.clear();
        for k in 0..n_points {
            let p = m.at(f, k) / to_mm;
            let valid = p.is_finite() && p != DVec3::ZERO;
            let xyz = if valid { p.to_array() } else { [0.0; 3] };
            for v in xyz {
                frame.extend((v as f32).to_le_bytes());
            }
            frame.extend((if valid { 0.0f32 } else { -1.0 }).to_le_bytes());
        }
        out.write_all(&frame)?;
        written += frame.len();
    }
    out.write_all(&vec![0u8; written.next_multiple_of(512) - written])
}
