//! A copy of a C3D file with a new EVENT group: the window's export of the hand labels as C3D
//! events (what Nexus, Mokka or Visual3D read as the trial's foot strikes and foot offs).
//!
//! Only the parameter section changes. The records of the original are kept byte for byte (each
//! re-linked to the next by its exact length) except the EVENT group's parameters, which are
//! written anew: `USED`, `CONTEXTS` (`Left`/`Right`/`General`), `LABELS` (`Foot Strike`,
//! `Foot Off`, or the file's own label), `DESCRIPTIONS`, `TIMES` (minutes, seconds on the file's
//! clock: seconds from frame 1 of the capture), `ICON_IDS` (1 strike, 2 off, 0 other),
//! `GENERIC_FLAGS`. Numbers are encoded for the file's processor (Intel, DEC, MIPS). When the
//! new section needs more 512-byte blocks than the original left before the data, the data
//! section moves down by whole blocks and both pointers to it (header word 9 and
//! `POINT:DATA_START`) are updated; the point and analog data are copied unchanged.
//!
//! No egui here.

use crate::session::{Foot, GaitEvent, Label};
use crate::trial::{Event, Side};

/// C3D dimensions are single bytes: one EVENT group holds at most this many events.
pub const MAX_EVENTS: usize = 255;

/// One event to write.
#[derive(Clone, Debug, PartialEq)]
pub struct C3dEvent {
    pub label: String,
    pub context: Side,
    pub time_s: f64,
    pub description: String,
    pub icon: i16,
}

impl C3dEvent {
    /// A hand label as Vicon names it (`Foot Strike` / `Foot Off` with the foot as context).
    pub fn from_label(l: &Label) -> C3dEvent {
        let (label, icon) = match l.event {
            GaitEvent::HeelStrike => ("Foot Strike", 1),
            GaitEvent::ToeOff => ("Foot Off", 2),
        };
        C3dEvent {
            label: label.into(),
            context: match l.side {
                Foot::Left => Side::Left,
                Foot::Right => Side::Right,
            },
            time_s: l.time_s,
            description: "hand label (locoproof)".into(),
            icon,
        }
    }

    /// One of the file's own events, kept as it was read.
    pub fn from_file(e: &Event) -> C3dEvent {
        C3dEvent {
            label: e.label.clone(),
            context: e.context,
            time_s: e.time_s,
            description: String::new(),
            icon: 0,
        }
    }
}

/// The events of the export: the hand labels, and the file's own events that are not a foot
/// strike or foot off of a foot (those are replaced by the hand labels). Returns the events and
/// how many of the file's gait events were replaced.
pub fn events_for_export(labels: &[Label], file_events: &[Event]) -> (Vec<C3dEvent>, usize) {
    let mut out: Vec<C3dEvent> = labels.iter().map(C3dEvent::from_label).collect();
    let mut replaced = 0;
    for e in file_events {
        if crate::session::classify_event(&e.label, e.context).is_some() {
            replaced += 1;
        } else {
            out.push(C3dEvent::from_file(e));
        }
    }
    out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    (out, replaced)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn i16(self, v: i16) -> [u8; 2] {
        match self {
            Processor::Mips => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        }
    }
    fn read_u16(self, b: &[u8]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes([b[0], b[1]]),
            _ => u16::from_le_bytes([b[0], b[1]]),
        }
    }
    fn f32(self, v: f32) -> [u8; 4] {
        match self {
            Processor::Intel => v.to_le_bytes(),
            Processor::Mips => v.to_be_bytes(),
            Processor::Dec => {
                // VAX F-float: four times the IEEE value, its 16-bit words swapped.
                if v == 0.0 {
                    return [0; 4];
                }
                let x = (v * 4.0).to_le_bytes();
                [x[2], x[3], x[0], x[1]]
            }
        }
    }
}

/// One record of the parameter section, as stored (without its link to the next record).
#[derive(Clone, Debug)]
struct Record {
    /// Negative: a group (its id is −id); positive: a parameter of group `id`.
    id: i8,
    name: String,
    /// The record's bytes after the link field (group: description; parameter: type, dims,
    /// data, description).
    body: Vec<u8>,
    /// The name length byte as stored (negative: locked).
    name_len: i8,
}

impl Record {
    fn bytes(&self, p: Processor, last: bool) -> Vec<u8> {
        let name = self.name.as_bytes();
        let mut out = Vec::with_capacity(4 + name.len() + self.body.len());
        out.push(self.name_len as u8);
        out.push(self.id as u8);
        out.extend_from_slice(name);
        // The link counts from the link field itself to the next record.
        let link = if last {
            0
        } else {
            (2 + self.body.len()) as i16
        };
        out.extend_from_slice(&p.i16(link));
        out.extend_from_slice(&self.body);
        out
    }
}

fn param(id: i8, name: &str, kind: i8, dims: &[usize], data: Vec<u8>, desc: &str) -> Record {
    let mut body = vec![kind as u8, dims.len() as u8];
    body.extend(dims.iter().map(|&d| d as u8));
    body.extend_from_slice(&data);
    let desc = &desc.as_bytes()[..desc.len().min(255)];
    body.push(desc.len() as u8);
    body.extend_from_slice(desc);
    Record {
        id,
        name: name.to_string(),
        body,
        name_len: name.len() as i8,
    }
}

/// Fixed-width, space-padded strings, column-major as C3D stores a character array.
fn chars(values: &[String], width: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * width);
    for v in values {
        let b: Vec<u8> = v.bytes().filter(u8::is_ascii).take(width).collect();
        out.extend_from_slice(&b);
        out.extend(std::iter::repeat_n(b' ', width - b.len()));
    }
    out
}

/// Reads the parameter section's records (the same walk as the reader: each record's link to
/// the next, ending at a link of 0, a zero name length, or the section's end).
fn records(bytes: &[u8], start: usize, end: usize, p: Processor) -> Result<Vec<Record>, String> {
    let mut out = Vec::new();
    let mut pos = start;
    let past = |what: &str, at: usize| format!("the parameter record at byte {at}: {what}");
    while pos + 2 <= end {
        let name_len = bytes[pos] as i8;
        let id = bytes[pos + 1] as i8;
        if name_len == 0 || id == 0 {
            break;
        }
        let n = name_len.unsigned_abs() as usize;
        let link_at = pos + 2 + n;
        if link_at + 2 > end {
            return Err(past("its name runs past the section", pos));
        }
        let name = String::from_utf8_lossy(&bytes[pos + 2..link_at]).into_owned();
        let link = p.read_u16(&bytes[link_at..link_at + 2]) as i16;
        let body_at = link_at + 2;
        // The record's exact length, from its own fields.
        let body_len = if id < 0 {
            let d = *bytes
                .get(body_at)
                .ok_or_else(|| past("no description", pos))? as usize;
            1 + d
        } else {
            let nd = *bytes
                .get(body_at + 1)
                .ok_or_else(|| past("no dimensions", pos))? as usize;
            let kind = bytes[body_at] as i8;
            let width = match kind {
                -1 | 1 => 1,
                2 => 2,
                4 => 4,
                _ => return Err(past(&format!("unknown type {kind}"), pos)),
            };
            let dims = bytes
                .get(body_at + 2..body_at + 2 + nd)
                .ok_or_else(|| past("its dimensions run past the section", pos))?;
            let count: usize = dims.iter().map(|&d| d as usize).product();
            let data_end = body_at + 2 + nd + count * width;
            let d = *bytes
                .get(data_end)
                .ok_or_else(|| past("its data run past the section", pos))?
                as usize;
            2 + nd + count * width + 1 + d
        };
        if body_at + body_len > end {
            return Err(past("it runs past the section", pos));
        }
        out.push(Record {
            id,
            name,
            body: bytes[body_at..body_at + body_len].to_vec(),
            name_len,
        });
        if link == 0 {
            break;
        }
        let next = link_at as i64 + i64::from(link);
        if next <= pos as i64 {
            return Err(past("its link points backwards", pos));
        }
        pos = next as usize;
    }
    Ok(out)
}

/// The bytes of `c3d` with its EVENT group replaced by `events` (see the module documentation).
pub fn with_events(c3d: &[u8], events: &[C3dEvent]) -> Result<Vec<u8>, String> {
    if c3d.len() < 1024 || c3d[1] != 0x50 {
        return Err("not a C3D file".into());
    }
    if events.len() > MAX_EVENTS {
        return Err(format!(
            "a C3D EVENT group holds at most {MAX_EVENTS} events; these are {} (export them as CSV)",
            events.len()
        ));
    }
    let at = Layout::of(c3d)?;
    let p = at.processor;
    let mut recs = records(c3d, at.pstart + 4, at.data_at, p)?;
    let event_id = event_group(&mut recs)?;
    recs.retain(|r| r.id != event_id);
    recs.extend(event_parameters(p, event_id, events));
    rewritten(c3d, &at, recs)
}

/// Where a C3D file's parameter section and data are.
#[derive(Clone, Copy)]
struct Layout {
    processor: Processor,
    /// The parameter section's first block (1-based) and its byte offset.
    pblock: usize,
    pstart: usize,
    /// The data section's first block (1-based) and its byte offset.
    data_block: usize,
    data_at: usize,
}

impl Layout {
    fn of(c3d: &[u8]) -> Result<Layout, String> {
        let pblock = c3d[0] as usize;
        let pstart = pblock.checked_sub(1).ok_or("parameter block 0")? * 512;
        if pblock < 2 || pstart + 4 > c3d.len() {
            return Err(format!("parameter block {pblock} is outside the file"));
        }
        let p = match c3d[pstart + 3] {
            84 => Processor::Intel,
            85 => Processor::Dec,
            86 => Processor::Mips,
            code => return Err(format!("unknown processor type {code}")),
        };
        let data_block = p.read_u16(&c3d[16..18]) as usize;
        if data_block <= pblock {
            return Err(format!(
                "the data section (block {data_block}) does not follow the parameters (block {pblock})"
            ));
        }
        let data_at = (data_block - 1) * 512;
        if data_at > c3d.len() {
            return Err(format!(
                "the data section (block {data_block}) is outside the file"
            ));
        }
        Ok(Layout {
            processor: p,
            pblock,
            pstart,
            data_block,
            data_at,
        })
    }
}

/// The id of the EVENT group, added (with the first free id) when the file has none.
fn event_group(recs: &mut Vec<Record>) -> Result<i8, String> {
    Ok(match group_id("EVENT", recs) {
        Some(id) => id,
        None => {
            let used: Vec<i8> = recs.iter().map(|r| r.id.unsigned_abs() as i8).collect();
            let id = (1..=127i8)
                .find(|i| !used.contains(i))
                .ok_or("no free group id")?;
            let desc = b"Events";
            let mut body = vec![desc.len() as u8];
            body.extend_from_slice(desc);
            recs.push(Record {
                id: -id,
                name: "EVENT".into(),
                body,
                name_len: 5,
            });
            id
        }
    })
}

/// The group's id of a group named `name` (any case).
fn group_id(name: &str, recs: &[Record]) -> Option<i8> {
    recs.iter()
        .find(|r| r.id < 0 && r.name.eq_ignore_ascii_case(name))
        .map(|r| r.id.unsigned_abs() as i8)
}

/// The EVENT group's parameters for `events` (group `id`).
fn event_parameters(p: Processor, id: i8, events: &[C3dEvent]) -> Vec<Record> {
    let mut recs = Vec::new();
    let n = events.len();
    let times: Vec<u8> = events
        .iter()
        .flat_map(|e| {
            let minutes = (e.time_s / 60.0).floor().max(0.0);
            let seconds = e.time_s - 60.0 * minutes;
            let mut b = p.f32(minutes as f32).to_vec();
            b.extend_from_slice(&p.f32(seconds as f32));
            b
        })
        .collect();
    let context = |s: Side| match s {
        Side::Left => "Left",
        Side::Right => "Right",
        Side::General => "General",
    };
    let contexts: Vec<String> = events.iter().map(|e| context(e.context).into()).collect();
    let labels: Vec<String> = events.iter().map(|e| e.label.clone()).collect();
    let descs: Vec<String> = events.iter().map(|e| e.description.clone()).collect();
    let ints = |v: &mut dyn Iterator<Item = i16>| -> Vec<u8> { v.flat_map(|x| p.i16(x)).collect() };
    recs.push(param(
        id,
        "USED",
        2,
        &[],
        p.i16(n as i16).to_vec(),
        "events used",
    ));
    recs.push(param(
        id,
        "CONTEXTS",
        -1,
        &[16, n],
        chars(&contexts, 16),
        "event contexts",
    ));
    recs.push(param(
        id,
        "LABELS",
        -1,
        &[32, n],
        chars(&labels, 32),
        "event labels",
    ));
    recs.push(param(
        id,
        "DESCRIPTIONS",
        -1,
        &[32, n],
        chars(&descs, 32),
        "event descriptions",
    ));
    recs.push(param(id, "TIMES", 4, &[2, n], times, "minutes, seconds"));
    recs.push(param(
        id,
        "ICON_IDS",
        2,
        &[n],
        ints(&mut events.iter().map(|e| e.icon)),
        "icon ids",
    ));
    recs.push(param(
        id,
        "GENERIC_FLAGS",
        2,
        &[n],
        ints(&mut std::iter::repeat_n(0, n)),
        "generic flags",
    ));
    recs
}

/// `c3d` with its parameter section made of `recs` (grown by whole blocks when needed; the
/// data moved after it, and POINT:DATA_START and the header's data block with it).
fn rewritten(c3d: &[u8], at: &Layout, mut recs: Vec<Record>) -> Result<Vec<u8>, String> {
    let Layout {
        processor: p,
        pblock,
        pstart,
        data_block,
        data_at,
    } = *at;
    // The section: its 4-byte header, then the records.
    let mut section = c3d[pstart..pstart + 4].to_vec();
    let count = recs.len();
    let point_id = group_id("POINT", &recs);
    let serialise = |recs: &[Record]| -> Vec<u8> {
        recs.iter()
            .enumerate()
            .flat_map(|(i, r)| r.bytes(p, i + 1 == count))
            .collect()
    };
    let body = serialise(&recs);
    let needed = (4 + body.len()).div_ceil(512);
    let available = data_block - pblock;
    let blocks = needed.max(available);
    if blocks > 255 {
        return Err("the parameter section would exceed 255 blocks".into());
    }
    let new_data_block = pblock + blocks;
    if new_data_block > u16::MAX as usize {
        return Err("the data section would start beyond block 65535".into());
    }
    let body = if new_data_block != data_block {
        // The data moves: POINT:DATA_START follows.
        if let Some(pid) = point_id {
            for r in recs.iter_mut() {
                if r.id == pid && r.name.eq_ignore_ascii_case("DATA_START") && r.body[0] == 2 {
                    let nd = r.body[1] as usize;
                    let at = 2 + nd;
                    let v = p.i16(new_data_block as u16 as i16);
                    r.body[at..at + 2].copy_from_slice(&v);
                }
            }
        }
        serialise(&recs)
    } else {
        body
    };
    section[2] = blocks as u8;
    section.extend_from_slice(&body);
    section.resize(blocks * 512, 0);
    let mut out = Vec::with_capacity(c3d.len() + section.len());
    out.extend_from_slice(&c3d[..pstart]);
    out.extend_from_slice(&section);
    out.extend_from_slice(&c3d[data_at..]);
    out[16..18].copy_from_slice(&p.i16(new_data_block as u16 as i16));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{self, OpenOptions};

    fn label(event: GaitEvent, side: Foot, time_s: f64) -> Label {
        Label {
            event,
            side,
            time_s,
        }
    }

    /// Hand labels written into copies of walking2 (Intel, DEC and MIPS encodings) read back
    /// as the file's events (label, foot, time to 1e-5 s), the classification giving the same
    /// labels back, and every marker and plate sample unchanged. 200 events need more
    /// parameter blocks: the data section moves and still reads the same.
    #[test]
    fn labels_round_trip_through_the_event_group_on_every_encoding() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        for file in ["walking2.c3d", "walking2_decreal.c3d", "walking2_mips.c3d"] {
            let bytes = std::fs::read(dir.join(file)).unwrap();
            let path = dir.join(file);
            let before = io::read_bytes(&path, &bytes, &OpenOptions::default()).unwrap();
            for count in [3usize, 200] {
                let labels: Vec<Label> = (0..count)
                    .map(|i| {
                        let side = if i % 2 == 0 { Foot::Left } else { Foot::Right };
                        let ev = if i % 3 == 0 {
                            GaitEvent::ToeOff
                        } else {
                            GaitEvent::HeelStrike
                        };
                        label(ev, side, 1.7 + i as f64 * 0.0071)
                    })
                    .collect();
                let (events, replaced) = events_for_export(&labels, &before.events);
                assert_eq!(replaced, 0, "walking2 has no events");
                let out = with_events(&bytes, &events).unwrap();
                let after = io::read_bytes(&path, &out, &OpenOptions::default())
                    .unwrap_or_else(|e| panic!("{file} with {count} events: {e}"));
                assert_eq!(after.events.len(), count, "{file}");
                let (back, skipped) = crate::session::labels_from_events(&after.events);
                assert_eq!(skipped, 0);
                let mut want = labels.clone();
                crate::session::sort_labels(&mut want);
                let mut got = back.clone();
                crate::session::sort_labels(&mut got);
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!((g.event, g.side), (w.event, w.side), "{file}");
                    assert!((g.time_s - w.time_s).abs() < 1e-5, "{file}: {g:?} vs {w:?}");
                }
                assert_eq!(after.markers.labels, before.markers.labels);
                assert_eq!(after.frames(), before.frames());
                for f in [0, before.frames() / 2, before.frames() - 1] {
                    for m in 0..before.markers.count() {
                        let (a, b) = (after.markers.at(f, m), before.markers.at(f, m));
                        assert!(a == b || (a.is_nan() && b.is_nan()), "{file} frame {f}");
                    }
                }
                assert_eq!(after.ground_reactions.len(), before.ground_reactions.len());
                for (a, b) in after.ground_reactions.iter().zip(&before.ground_reactions) {
                    assert_eq!(a.force_n, b.force_n, "{file}");
                }
                if count == 200 {
                    assert!(out.len() > bytes.len(), "the data section moved");
                }
            }
        }
    }

    /// The file's own gait events are replaced by the hand labels; its other events are kept;
    /// more than 255 events are refused with a message; a file that is not C3D is refused.
    #[test]
    fn what_is_kept_and_what_is_refused() {
        let file_events = vec![
            Event {
                label: "Foot Strike".into(),
                context: Side::Left,
                time_s: 1.0,
                frame: 0,
            },
            Event {
                label: "Event".into(),
                context: Side::General,
                time_s: 2.0,
                frame: 0,
            },
        ];
        let labels = [label(GaitEvent::HeelStrike, Foot::Right, 1.5)];
        let (ev, replaced) = events_for_export(&labels, &file_events);
        assert_eq!(replaced, 1);
        assert_eq!(ev.len(), 2);
        assert_eq!(ev[0].label, "Foot Strike");
        assert_eq!(ev[0].context, Side::Right);
        assert_eq!(ev[1].label, "Event");
        let many: Vec<C3dEvent> = (0..300)
            .map(|i| C3dEvent::from_label(&label(GaitEvent::ToeOff, Foot::Left, i as f64)))
            .collect();
        let bytes = std::fs::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d"),
        )
        .unwrap();
        assert!(with_events(&bytes, &many)
            .unwrap_err()
            .contains("at most 255"));
        assert!(with_events(b"not a c3d", &ev).is_err());
        assert!(with_events(&vec![0u8; 2048], &ev).is_err());
    }
}
