//! Session files: the user's hand labels of gait events for one trial.
//!
//! A session holds the *visual* reference of the support phases: the heel strikes and toe offs
//! that a person placed by looking at the motion (or imported from the file's own C3D events and
//! then checked). Support-phase detection reads it to score its detectors.
//!
//! # Where
//!
//! Beside the trial, named after the trial's whole file name plus [`SUFFIX`]:
//! `walking2.c3d` → `walking2.c3d.locoproof.json` ([`path_beside`]). The embedded sample trial
//! has no directory of its own: its session lives in the application's data directory
//! (`$XDG_DATA_HOME/locoproof/`, by default `~/.local/share/locoproof/`), named the same way
//! after the sample's file name ([`path_in`]).
//!
//! # Format, version 1
//!
//! UTF-8 JSON, one object:
//!
//! ```json
//! {
//!   "version": 1,
//!   "trial": "walking2.c3d",
//!   "labels": [
//!     { "event": "heel_strike", "side": "left",  "time_s": 0.512 },
//!     { "event": "toe_off",     "side": "right", "time_s": 0.644 }
//!   ],
//!   "settings": {}
//! }
//! ```
//!
//! - `version`: the integer 1. A reader refuses any other version (and the application never
//!   overwrites a file it could not read).
//! - `trial`: the trial's file name (no directory), for the reader's information; a session is
//!   found by its own file name, not by this field.
//! - `labels`: in time order when written (readers must not rely on it). `event` is
//!   `"heel_strike"` (initial contact, foot strike) or `"toe_off"` (foot off); `side` is
//!   `"left"` or `"right"`; `time_s` is a finite number of seconds **on the file's own clock**,
//!   the clock of [`crate::trial::Trial::first_frame_time_s`] and
//!   [`crate::trial::Trial::frame_time_s`] (for a C3D file, frame *k* (zero-based) is at
//!   `first_frame_time_s + k / point_rate_hz`). Labels placed by hand sit on a point frame's
//!   time; imported ones keep the file's event time, which need not fall on a frame.
//! - `settings`: optional, an object of application settings for this trial; readers ignore
//!   it, and the application keeps keys it does not know.
//! - `plates`: optional (absent in files written before it, and when empty), the foot the user
//!   gave a force-plate contact instead of the automatic one:
//!   `{ "series": "fp1", "start_s": 0.43, "end_s": 1.08, "foot": "left" }`, `foot` one of
//!   `"left"`, `"right"` or `"invalid"` (not a measured stance: the analysis assigns that
//!   contact to no foot, so no stance over it is compared with the plates). `series` is the
//!   ground-reaction series' name as the reader gives it (`fp1`, `ground_force` …), `start_s`
//!   and `end_s` the contact's first and last sample on the file's clock as the analysis found
//!   it; a choice applies to the contact of that series whose middle lies within
//!   `start_s`–`end_s` ([`PlateAssignment::applies_to`]), so that a contact found a few samples
//!   longer or shorter (another threshold) keeps its choice. A contact with no entry is
//!   assigned automatically. Older readers of version 1 ignore the field.
//!
//! # Writing
//!
//! [`save`] is atomic: the new content goes to a temporary file in the same directory, is
//! flushed to the disk (`fsync`), the previous session (if any) is kept as `NAME.bak` (a hard
//! link, else a copy), and only then is the temporary file renamed over the session. A failure
//! at any step leaves the previous session in place; a crash leaves either the old or the new
//! file, never a half-written one.
//!
//! # Two writers
//!
//! Two windows (or a window and an editor, or two processes) may hold the same session. Each
//! remembers the [`Stamp`] of the file as it read or last wrote it (its length, modification
//! time and a hash of its bytes); [`save_checked`] writes only if the file on disk still has that
//! stamp, checked under an advisory lock on the session's folder (so that two locoproof
//! processes cannot both pass the check) just before the rename, and otherwise refuses with
//! [`SessionError::Changed`], leaving the other writer's file as it is. The caller then asks the
//! user: reload theirs, keep mine beside it ([`mine_path`]), or overwrite.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::trial::{Event, Side};

/// The format version this module reads and writes.
pub const VERSION: u32 = 1;
/// Largest session file read: 16 MiB (a session of ten thousand labels is under 1 MB).
pub const MAX_SESSION_BYTES: u64 = 16 << 20;
/// Appended to the trial's file name to name its session.
pub const SUFFIX: &str = ".locoproof.json";

/// A gait event that a label marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitEvent {
    /// Initial contact of the foot (heel strike, foot strike).
    HeelStrike,
    /// End of the foot's contact (toe off, foot off).
    ToeOff,
}

impl GaitEvent {
    pub fn name(self) -> &'static str {
        match self {
            GaitEvent::HeelStrike => "heel strike",
            GaitEvent::ToeOff => "toe off",
        }
    }
}

/// The foot a label belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    Left,
    Right,
}

impl Foot {
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }
}

impl From<Foot> for Side {
    fn from(f: Foot) -> Side {
        match f {
            Foot::Left => Side::Left,
            Foot::Right => Side::Right,
        }
    }
}

/// One hand label: an event of one foot at a time on the file's clock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Label {
    pub event: GaitEvent,
    pub side: Foot,
    pub time_s: f64,
}

impl Label {
    /// "left heel strike at 1.234 s".
    pub fn describe(&self) -> String {
        format!(
            "{} {} at {:.3} s",
            self.side.name(),
            self.event.name(),
            self.time_s
        )
    }
}

/// The content of a session file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Session {
    pub version: u32,
    /// The trial's file name (no directory).
    pub trial: String,
    pub labels: Vec<Label>,
    #[serde(default, skip_serializing_if = "serde_json::Map::is_empty")]
    pub settings: serde_json::Map<String, serde_json::Value>,
    /// The force-plate contacts given a foot by hand (see the module documentation).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plates: Vec<PlateAssignment>,
}

/// What the user says a force-plate contact is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlateChoice {
    /// The left foot's.
    Left,
    /// The right foot's.
    Right,
    /// Not a measured stance (two feet on the plate, a foot half off it, a stumble): assigned
    /// to no foot.
    Invalid,
}

impl PlateChoice {
    pub const ALL: [PlateChoice; 3] = [PlateChoice::Left, PlateChoice::Right, PlateChoice::Invalid];

    pub fn name(self) -> &'static str {
        match self {
            PlateChoice::Left => "left",
            PlateChoice::Right => "right",
            PlateChoice::Invalid => "invalid",
        }
    }

    /// The foot, unless the contact is invalid.
    pub fn side(self) -> Option<Side> {
        match self {
            PlateChoice::Left => Some(Side::Left),
            PlateChoice::Right => Some(Side::Right),
            PlateChoice::Invalid => None,
        }
    }
}

/// One force-plate contact given a foot (or declared invalid) by hand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlateAssignment {
    /// The ground-reaction series' name (`fp1`, …).
    pub series: String,
    /// The contact's first and last sample, s on the file's clock.
    pub start_s: f64,
    pub end_s: f64,
    pub foot: PlateChoice,
}

impl PlateAssignment {
    /// Whether this choice is the one of the contact of `series` from `start_s` to `end_s`:
    /// the same series, and the contact's middle within this one's span.
    pub fn applies_to(&self, series: &str, start_s: f64, end_s: f64) -> bool {
        let mid = 0.5 * (start_s + end_s);
        self.series == series && self.start_s <= mid && mid <= self.end_s
    }
}

/// The choice made for the contact of `series` from `start_s` to `end_s`, if any.
pub fn plate_choice(
    choices: &[PlateAssignment],
    series: &str,
    start_s: f64,
    end_s: f64,
) -> Option<PlateChoice> {
    choices
        .iter()
        .find(|c| c.applies_to(series, start_s, end_s))
        .map(|c| c.foot)
}

impl Session {
    pub fn new(trial: impl Into<String>) -> Session {
        Session {
            version: VERSION,
            trial: trial.into(),
            labels: Vec::new(),
            settings: serde_json::Map::new(),
            plates: Vec::new(),
        }
    }

    /// The labels in time order (then left before right, heel strike before toe off).
    pub fn sorted_labels(&self) -> Vec<Label> {
        let mut labels = self.labels.clone();
        sort_labels(&mut labels);
        labels
    }

    /// The JSON text as [`save`] writes it (labels in time order, trailing newline).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let sorted = Session {
            labels: self.sorted_labels(),
            ..self.clone()
        };
        let mut text = serde_json::to_string_pretty(&sorted)?;
        text.push('\n');
        Ok(text)
    }
}

/// Sorts labels by time, then foot, then event.
pub fn sort_labels(labels: &mut [Label]) {
    labels.sort_by(|a, b| {
        a.time_s
            .total_cmp(&b.time_s)
            .then((a.side as u8).cmp(&(b.side as u8)))
            .then((a.event as u8).cmp(&(b.event as u8)))
    });
}

/// What went wrong reading or writing a session, and where.
#[derive(Debug, Error)]
pub enum SessionError {
    #[error("cannot read the session: {why}")]
    Read { path: PathBuf, why: String },
    #[error(
        "the session {path} is not a valid session file (line {line}, column {column}): {why}"
    )]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        why: String,
    },
    #[error("the session {path} has version {found}; this locoproof reads version {VERSION}")]
    Version { path: PathBuf, found: u32 },
    #[error("the session {path} is invalid: {why}")]
    Invalid { path: PathBuf, why: String },
    #[error("cannot write the session {path}: {what}: {cause}")]
    Write {
        path: PathBuf,
        what: String,
        cause: io::Error,
    },
    #[error(
        "the session {path} was changed on disk since it was read here (by another window or program): {what}; it was not overwritten"
    )]
    Changed { path: PathBuf, what: String },
    #[error("the session was not saved: {cause}")]
    Save {
        path: PathBuf,
        cause: crate::io::write::WriteError,
    },
}

/// The session of the trial at `trial_path`: `NAME.EXT` → `NAME.EXT.locoproof.json` beside it.
/// `None` when the path has no file name.
pub fn path_beside(trial_path: &Path) -> Option<PathBuf> {
    let name = trial_path.file_name()?;
    let mut file = name.to_os_string();
    file.push(SUFFIX);
    Some(trial_path.with_file_name(file))
}

/// The session of a trial named `trial_name` kept in `dir` (the embedded sample's case).
pub fn path_in(dir: &Path, trial_name: &str) -> PathBuf {
    dir.join(format!("{trial_name}{SUFFIX}"))
}

/// Where [`save`] keeps the previous version of `session_path`: `….locoproof.json.bak`.
pub fn backup_path(session_path: &Path) -> PathBuf {
    let mut name = session_path.as_os_str().to_os_string();
    name.push(".bak");
    PathBuf::from(name)
}

/// Where "keep mine" writes this window's labels when the session changed on disk:
/// `NAME.locoproof.json` → `NAME.locoproof.mine.json`, or `….mine-2.json`, `….mine-3.json`, … when
/// that name is taken (an earlier copy is never replaced).
pub fn mine_path(session_path: &Path) -> PathBuf {
    let name = session_path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let stem = name.strip_suffix(".json").unwrap_or(&name).to_string();
    let mut k = 1;
    loop {
        let file = if k == 1 {
            format!("{stem}.mine.json")
        } else {
            format!("{stem}.mine-{k}.json")
        };
        let p = session_path.with_file_name(file);
        if !p.exists() && fs::symlink_metadata(&p).is_err() {
            return p;
        }
        k += 1;
    }
}

/// What a session file was when it was read or written here: enough to tell that someone else
/// wrote it since. Two stamps are the same file content when their lengths and hashes are
/// equal (a rewrite with the very same bytes loses nothing); the modification time is kept for
/// the message.
#[derive(Clone, Copy, Debug)]
pub struct Stamp {
    pub len: u64,
    /// FNV-1a (64 bits) of the bytes.
    pub hash: u64,
    pub modified: Option<std::time::SystemTime>,
}

impl PartialEq for Stamp {
    fn eq(&self, other: &Stamp) -> bool {
        self.len == other.len && self.hash == other.hash
    }
}

impl Stamp {
    fn of(bytes: &[u8], modified: Option<std::time::SystemTime>) -> Stamp {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        Stamp {
            len: bytes.len() as u64,
            hash: h,
            modified,
        }
    }
}

/// The stamp of the file at `path` now: `None` when there is no file.
pub fn stamp(path: &Path) -> Result<Option<Stamp>, SessionError> {
    Ok(read_raw(path)?.map(|(bytes, modified)| Stamp::of(&bytes, modified)))
}

/// A session file's bytes and its modification time.
type RawFile = (Vec<u8>, Option<std::time::SystemTime>);

/// The bytes of the session file and its modification time; `None` when there is no file.
fn read_raw(path: &Path) -> Result<Option<RawFile>, SessionError> {
    // Only a regular file (or a link to one) is a session: a pipe of that name beside a trial
    // would make whoever reads it (a survey, an analysis) wait for ever.
    let meta = match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => {
            return Err(SessionError::Read {
                path: path.to_path_buf(),
                why: "not a regular file (a pipe, a device or a folder): not read".into(),
            })
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Ok(m) => Some(m),
        Err(_) => None,
    };
    match crate::io::read_limited(path, MAX_SESSION_BYTES) {
        Ok(b) => Ok(Some((b, meta.and_then(|m| m.modified().ok())))),
        Err(crate::io::ReadError::Io { cause, .. }) if cause.kind() == io::ErrorKind::NotFound => {
            Ok(None)
        }
        Err(e) => Err(SessionError::Read {
            path: path.to_path_buf(),
            why: e.to_string(),
        }),
    }
}

/// Parses a session from its JSON text; `path` names it in errors.
pub fn parse(path: &Path, text: &str) -> Result<Session, SessionError> {
    // The version first, so that a newer file says so rather than failing on a new field.
    #[derive(Deserialize)]
    struct Head {
        version: Option<u32>,
    }
    let parse_error = |e: serde_json::Error| SessionError::Parse {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        why: e.to_string(),
    };
    // A byte-order mark (some editors write one) is not part of the JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let head: Head = serde_json::from_str(text).map_err(parse_error)?;
    match head.version {
        Some(VERSION) => {}
        Some(found) => {
            return Err(SessionError::Version {
                path: path.to_path_buf(),
                found,
            })
        }
        None => {
            return Err(SessionError::Invalid {
                path: path.to_path_buf(),
                why: "no \"version\" field".into(),
            })
        }
    }
    let session: Session = serde_json::from_str(text).map_err(parse_error)?;
    if let Some(bad) = session.labels.iter().find(|l| !l.time_s.is_finite()) {
        return Err(SessionError::Invalid {
            path: path.to_path_buf(),
            why: format!("label time {} is not a finite number", bad.time_s),
        });
    }
    if let Some(bad) = session
        .plates
        .iter()
        .find(|p| !(p.start_s.is_finite() && p.end_s.is_finite() && p.start_s <= p.end_s))
    {
        return Err(SessionError::Invalid {
            path: path.to_path_buf(),
            why: format!(
                "the plate contact of {} from {} s to {} s is not a span of finite times",
                bad.series, bad.start_s, bad.end_s
            ),
        });
    }
    Ok(session)
}

/// Reads the session at `path`: `Ok(None)` when there is no such file, an error when the file
/// exists but cannot be read or is not a valid session (the caller must then leave it alone).
pub fn load(path: &Path) -> Result<Option<Session>, SessionError> {
    Ok(load_stamped(path)?.map(|(s, _)| s))
}

/// [`load`], with the [`Stamp`] of the bytes it parsed (for [`save_checked`]). When the file
/// exists but does not parse, the error is returned; [`stamp`] still tells its stamp.
pub fn load_stamped(path: &Path) -> Result<Option<(Session, Stamp)>, SessionError> {
    let Some((bytes, modified)) = read_raw(path)? else {
        return Ok(None);
    };
    let text = std::str::from_utf8(&bytes).map_err(|e| SessionError::Parse {
        path: path.to_path_buf(),
        line: bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1,
        column: 0,
        why: "not UTF-8 text".into(),
    })?;
    let session = parse(path, text)?;
    Ok(Some((session, Stamp::of(&bytes, modified))))
}

/// Writes `session` to `path` atomically ([`crate::io::write`]), keeping the previous file as
/// [`backup_path`], whatever the file holds now (a copy the user asked for, a new file: see
/// [`save_checked`] for the session a window keeps).
pub fn save(path: &Path, session: &Session) -> Result<(), SessionError> {
    save_via(path, session, None, |w, bytes| w.write_all(bytes)).map(|_| ())
}

/// Writes `session` to `path` as [`save`] does, but only if the file on disk is still the one
/// this writer read or last wrote: `expected` is its [`Stamp`], `None` when there was no file.
/// Otherwise nothing is written and the error is [`SessionError::Changed`]. The check is made
/// just before the rename, under an advisory lock on the folder (held by every locoproof that
/// saves there with this function). Returns the stamp of what was written.
pub fn save_checked(
    path: &Path,
    session: &Session,
    expected: Option<&Stamp>,
) -> Result<Stamp, SessionError> {
    save_via(path, session, Some(expected), |w, bytes| w.write_all(bytes))
}

/// An advisory lock on the folder of `path` (where the platform can lock a folder; `None`
/// otherwise, and the content check alone then guards the save). Released when dropped.
fn lock_folder(path: &Path) -> Option<fs::File> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let f = fs::File::open(dir).ok()?;
    f.lock().ok()?;
    Some(f)
}

/// What the file holds now against what the writer expects; `Err` says how it differs.
fn check_unchanged(path: &Path, expected: Option<&Stamp>) -> Result<(), String> {
    let now = stamp(path).map_err(|e| format!("it cannot be read now ({e})"))?;
    match (expected, now) {
        (None, None) => Ok(()),
        (Some(e), Some(n)) if *e == n => Ok(()),
        (None, Some(n)) => Err(format!(
            "it did not exist when read here and now holds {} bytes",
            n.len
        )),
        (Some(_), None) => Err("it was removed".into()),
        (Some(e), Some(n)) => {
            let when = n
                .modified
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or_else(String::new, |d| {
                    let s = d.as_secs() % 86_400;
                    format!(
                        ", modified at {:02}:{:02}:{:02} UTC",
                        s / 3600,
                        s / 60 % 60,
                        s % 60
                    )
                });
            Err(format!("{} bytes then, {} bytes now{when}", e.len, n.len))
        }
    }
}

/// [`save`] with the step that writes the bytes into the temporary file given (tests make it
/// fail half-way); `expected`: `Some` for [`save_checked`].
fn save_via(
    path: &Path,
    session: &Session,
    expected: Option<Option<&Stamp>>,
    write: impl FnOnce(&mut dyn Write, &[u8]) -> io::Result<()>,
) -> Result<Stamp, SessionError> {
    if let Some(bad) = session.labels.iter().find(|l| !l.time_s.is_finite()) {
        return Err(SessionError::Invalid {
            path: path.to_path_buf(),
            why: format!("label time {} is not a finite number", bad.time_s),
        });
    }
    let text = session.to_json().map_err(|e| SessionError::Invalid {
        path: path.to_path_buf(),
        why: format!("cannot encode JSON: {e}"),
    })?;
    let _lock = expected.and_then(|_| lock_folder(path));
    let changed = std::cell::RefCell::new(None);
    let written = crate::io::write::write_atomic_with(
        path,
        |w| write(w, text.as_bytes()),
        |dest| {
            if let Some(expected) = expected {
                if let Err(what) = check_unchanged(dest, expected) {
                    *changed.borrow_mut() = Some(what);
                    return Err(io::Error::other("the session changed on disk"));
                }
            }
            if dest.exists() {
                keep_backup(dest).map_err(|e| {
                    io::Error::new(
                        e.kind(),
                        format!(
                            "cannot keep the backup {}: {e}",
                            backup_path(dest).display()
                        ),
                    )
                })?;
            }
            Ok(())
        },
    );
    if let Some(what) = changed.into_inner() {
        return Err(SessionError::Changed {
            path: path.to_path_buf(),
            what,
        });
    }
    written.map_err(|cause| SessionError::Save {
        path: path.to_path_buf(),
        cause,
    })?;
    let modified = fs::metadata(path).and_then(|m| m.modified()).ok();
    Ok(Stamp::of(text.as_bytes(), modified))
}

/// `path` → `path.bak`: a hard link to the current file (so the rename that follows leaves the
/// backup holding the old content), or a copy where links are not possible.
fn keep_backup(path: &Path) -> io::Result<()> {
    let bak = backup_path(path);
    match fs::remove_file(&bak) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    if fs::hard_link(path, &bak).is_err() {
        fs::copy(path, &bak)?;
        fs::File::open(&bak)?.sync_all()?;
    }
    Ok(())
}

/// Moves an unreadable session out of the way (`NAME.unreadable-UNIXSECONDS`) so that a new one
/// can be written; the old file is renamed, never deleted. Returns where it went.
pub fn set_aside(path: &Path) -> Result<PathBuf, SessionError> {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut name = path.as_os_str().to_os_string();
    name.push(format!(".unreadable-{secs}"));
    let to = PathBuf::from(name);
    fs::rename(path, &to).map_err(|cause| SessionError::Write {
        path: path.to_path_buf(),
        what: format!("cannot rename it to {}", to.display()),
        cause,
    })?;
    Ok(to)
}

/// What a C3D event label means, if it is a heel strike or a toe off of one foot.
///
/// Understands the Vicon/Nexus names ("Foot Strike", "Foot Off" with the context Left/Right),
/// "Heel Strike", "Toe Off", "Initial Contact", and the abbreviations HS, FS, IC, TO, FO with an
/// L/R prefix (LHS, RHS, LTO, RTO, LFS, RFO, …) or a Left/Right context. A "General" event, or
/// one whose foot cannot be told, gives `None`.
pub fn classify_event(label: &str, context: Side) -> Option<(GaitEvent, Foot)> {
    let lower = label.trim().to_ascii_lowercase();
    let bare = lower.rsplit(':').next().unwrap_or(&lower).trim();
    let words: Vec<&str> = bare
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let has = |w: &str| words.contains(&w);
    let mut side = match context {
        Side::Left => Some(Foot::Left),
        Side::Right => Some(Foot::Right),
        Side::General => None,
    };
    if has("left") || has("l") {
        side = side.or(Some(Foot::Left));
    } else if has("right") || has("r") {
        side = side.or(Some(Foot::Right));
    }
    let mut event = if has("strike") || has("contact") {
        Some(GaitEvent::HeelStrike)
    } else if has("off") && !has("heel") {
        Some(GaitEvent::ToeOff)
    } else {
        None
    };
    if event.is_none() {
        // Abbreviations: one word, optionally with an L/R prefix.
        for w in &words {
            let (prefix, rest) = match w.as_bytes().first() {
                Some(b'l') if w.len() == 3 => (Some(Foot::Left), &w[1..]),
                Some(b'r') if w.len() == 3 => (Some(Foot::Right), &w[1..]),
                _ => (None, &w[..]),
            };
            let kind = match rest {
                "hs" | "fs" | "ic" => Some(GaitEvent::HeelStrike),
                "to" | "fo" => Some(GaitEvent::ToeOff),
                _ => None,
            };
            if kind.is_some() {
                event = kind;
                side = side.or(prefix);
                break;
            }
        }
    }
    Some((event?, side?))
}

/// The heel strikes and toe offs among a file's events, as labels (times kept as the file has
/// them), and how many events were not gait events of a known foot.
pub fn labels_from_events(events: &[Event]) -> (Vec<Label>, usize) {
    let mut labels = Vec::new();
    let mut skipped = 0;
    for e in events {
        match classify_event(&e.label, e.context) {
            Some((event, side)) if e.time_s.is_finite() => labels.push(Label {
                event,
                side,
                time_s: e.time_s,
            }),
            _ => skipped += 1,
        }
    }
    (labels, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    /// A fresh, empty directory under the system temp dir, removed on drop.
    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> TempDir {
            static N: AtomicU64 = AtomicU64::new(0);
            let p = std::env::temp_dir().join(format!(
                "locoproof-session-{tag}-{}-{}",
                std::process::id(),
                N.fetch_add(1, Ordering::Relaxed)
            ));
            let _ = fs::remove_dir_all(&p);
            fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn sample() -> Session {
        let mut s = Session::new("walking2.c3d");
        s.labels = vec![
            Label {
                event: GaitEvent::ToeOff,
                side: Foot::Right,
                time_s: 0.644,
            },
            Label {
                event: GaitEvent::HeelStrike,
                side: Foot::Left,
                time_s: 0.512,
            },
        ];
        s
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A session written before the plate choices reads (no `plates`); one with them reads
    /// them back, writes none when empty, and a choice applies to a contact whose middle is in
    /// its span; a span that ends before it starts is refused.
    #[test]
    fn plate_choices_are_optional_and_round_trip() {
        let p = Path::new("t.c3d.locoproof.json");
        let old = r#"{"version": 1, "trial": "t.c3d", "labels": []}"#;
        assert!(parse(p, old).unwrap().plates.is_empty());
        assert!(!sample().to_json().unwrap().contains("plates"));
        let mut s = sample();
        s.plates.push(PlateAssignment {
            series: "fp2".into(),
            start_s: 2.25,
            end_s: 2.76,
            foot: PlateChoice::Invalid,
        });
        let text = s.to_json().unwrap();
        assert!(text.contains(r#""foot": "invalid""#), "{text}");
        // (labels are written in time order)
        let back = parse(p, &text).unwrap();
        assert_eq!(back.plates, s.plates);
        assert_eq!(back.labels, s.sorted_labels());
        assert_eq!(
            plate_choice(&s.plates, "fp2", 2.24, 2.77),
            Some(PlateChoice::Invalid)
        );
        assert_eq!(plate_choice(&s.plates, "fp1", 2.24, 2.77), None);
        assert_eq!(plate_choice(&s.plates, "fp2", 2.8, 3.2), None);
        let bad = text.replace("2.76", "1.0");
        assert!(matches!(parse(p, &bad), Err(SessionError::Invalid { .. })));
    }

    #[test]
    fn paths_follow_the_trial_file_name() {
        assert_eq!(
            path_beside(Path::new("/data/walking2.c3d")).unwrap(),
            Path::new("/data/walking2.c3d.locoproof.json")
        );
        assert_eq!(
            path_in(Path::new("/d"), "subject01_walk1.trc"),
            Path::new("/d/subject01_walk1.trc.locoproof.json")
        );
        assert_eq!(
            backup_path(Path::new("/d/a.c3d.locoproof.json")),
            Path::new("/d/a.c3d.locoproof.json.bak")
        );
    }

    /// The documented format, byte for byte, and back.
    #[test]
    fn round_trip_in_the_documented_format() {
        let dir = TempDir::new("roundtrip");
        let path = dir.0.join("walking2.c3d.locoproof.json");
        let mut s = sample();
        s.settings
            .insert("note".into(), serde_json::Value::from("kept as is"));
        save(&path, &s).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["version"], 1);
        assert_eq!(v["trial"], "walking2.c3d");
        // Written in time order.
        assert_eq!(v["labels"][0]["event"], "heel_strike");
        assert_eq!(v["labels"][0]["side"], "left");
        assert_eq!(v["labels"][0]["time_s"], 0.512);
        assert_eq!(v["labels"][1]["event"], "toe_off");
        assert_eq!(v["labels"][1]["side"], "right");
        assert_eq!(v["settings"]["note"], "kept as is");
        let back = load(&path).unwrap().unwrap();
        assert_eq!(back.labels, s.sorted_labels());
        assert_eq!(back.settings, s.settings);
        assert_eq!(back.trial, "walking2.c3d");
        // No temporary file is left behind.
        assert_eq!(leftovers(&dir.0), vec!["walking2.c3d.locoproof.json"]);
    }

    #[test]
    fn a_missing_session_is_none_and_settings_are_optional() {
        let dir = TempDir::new("missing");
        assert!(load(&dir.0.join("nope.locoproof.json")).unwrap().is_none());
        let s = parse(
            Path::new("x"),
            r#"{"version":1,"trial":"t.c3d","labels":[{"event":"toe_off","side":"left","time_s":1.5}]}"#,
        )
        .unwrap();
        assert_eq!(s.labels.len(), 1);
        assert!(s.settings.is_empty());
    }

    /// The second save keeps the first version as `.bak`.
    #[test]
    fn saving_again_keeps_the_previous_version_as_bak() {
        let dir = TempDir::new("bak");
        let path = dir.0.join("t.c3d.locoproof.json");
        let first = sample();
        save(&path, &first).unwrap();
        let mut second = first.clone();
        second.labels.pop();
        save(&path, &second).unwrap();
        assert_eq!(load(&path).unwrap().unwrap().labels.len(), 1);
        let bak = fs::read_to_string(backup_path(&path)).unwrap();
        assert_eq!(parse(&path, &bak).unwrap().labels.len(), 2);
    }

    /// A write that fails half-way (disk full, I/O error) leaves the old session intact and no
    /// temporary file behind.
    #[test]
    fn a_failed_write_keeps_the_old_session() {
        let dir = TempDir::new("failwrite");
        let path = dir.0.join("t.c3d.locoproof.json");
        save(&path, &sample()).unwrap();
        let before = fs::read(&path).unwrap();
        let mut changed = sample();
        changed.labels.clear();
        let r = save_via(&path, &changed, None, |f, bytes| {
            f.write_all(&bytes[..bytes.len() / 2])?;
            Err(io::Error::other("simulated: no space left on device"))
        });
        let e = r.unwrap_err();
        assert!(e.to_string().contains("no space left"), "{e}");
        assert_eq!(fs::read(&path).unwrap(), before);
        assert_eq!(leftovers(&dir.0), vec!["t.c3d.locoproof.json"]);
    }

    /// When the backup cannot be kept (its name is taken by a non-empty directory), the save
    /// stops before replacing anything: the old session stays, no temporary file is left.
    #[test]
    fn a_failed_backup_keeps_the_old_session() {
        let dir = TempDir::new("failbak");
        let path = dir.0.join("t.c3d.locoproof.json");
        save(&path, &sample()).unwrap();
        let before = fs::read(&path).unwrap();
        let bak = backup_path(&path);
        fs::create_dir(&bak).unwrap();
        fs::write(bak.join("x"), b"x").unwrap();
        let mut changed = sample();
        changed.labels.clear();
        let e = save(&path, &changed).unwrap_err();
        assert!(e.to_string().contains("backup"), "{e}");
        assert_eq!(fs::read(&path).unwrap(), before);
        assert_eq!(
            leftovers(&dir.0),
            vec!["t.c3d.locoproof.json", "t.c3d.locoproof.json.bak"]
        );
    }

    /// On a read-only directory (effective for a non-root user) the save fails and the old
    /// session stays.
    #[cfg(unix)]
    #[test]
    fn a_read_only_directory_keeps_the_old_session() {
        use std::os::unix::fs::PermissionsExt;
        let dir = TempDir::new("readonly");
        let path = dir.0.join("t.c3d.locoproof.json");
        save(&path, &sample()).unwrap();
        let before = fs::read(&path).unwrap();
        fs::set_permissions(&dir.0, fs::Permissions::from_mode(0o555)).unwrap();
        let probe = fs::File::create(dir.0.join("probe"));
        if probe.is_ok() {
            // Root ignores directory permissions: nothing to check here (covered by the two
            // tests above).
            let _ = fs::remove_file(dir.0.join("probe"));
        } else {
            let mut changed = sample();
            changed.labels.clear();
            assert!(save(&path, &changed).is_err());
            assert_eq!(fs::read(&path).unwrap(), before);
        }
        fs::set_permissions(&dir.0, fs::Permissions::from_mode(0o755)).unwrap();
    }

    /// A corrupt session is an error that says where, and reading it changes nothing.
    #[test]
    fn a_corrupt_session_is_an_error_and_is_left_alone() {
        let dir = TempDir::new("corrupt");
        let path = dir.0.join("t.c3d.locoproof.json");
        let garbage = b"{\"version\": 1, \"trial\": \"t.c3d\", \"labels\": [{\"event\": \"heel_str";
        fs::write(&path, garbage).unwrap();
        let e = load(&path).unwrap_err();
        assert!(matches!(e, SessionError::Parse { line: 1, .. }), "{e}");
        assert_eq!(fs::read(&path).unwrap(), garbage);
        for (text, want) in [
            (r#"{"version": 2, "trial": "t", "labels": []}"#, "version 2"),
            (r#"{"trial": "t", "labels": []}"#, "no \"version\""),
            (
                r#"{"version": 1, "trial": "t", "labels": [{"event": "jump", "side": "left", "time_s": 1}]}"#,
                "jump",
            ),
            (
                r#"{"version": 1, "trial": "t", "labels": [{"event": "toe_off", "side": "middle", "time_s": 1}]}"#,
                "middle",
            ),
        ] {
            let e = parse(&path, text).unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
        fs::write(&path, [0xff, 0xfe, 0x00]).unwrap();
        assert!(load(&path).is_err());
    }

    /// Two writers of one session: the second, whose stamp is of the file before the first
    /// wrote, is refused and the first's file is left byte for byte; a writer whose stamp is
    /// current writes; a rewrite with the very same bytes is no change.
    #[test]
    fn save_checked_refuses_a_file_changed_since_it_was_read() {
        let dir = TempDir::new("checked");
        let path = dir.0.join("t.c3d.locoproof.json");
        // Both read the file when it did not exist.
        let mut first = sample();
        let stamp_first = save_checked(&path, &first, None).unwrap();
        let theirs = fs::read(&path).unwrap();
        let mut second = Session::new("walking2.c3d");
        second.labels.push(Label {
            event: GaitEvent::HeelStrike,
            side: Foot::Right,
            time_s: 2.0,
        });
        let e = save_checked(&path, &second, None).unwrap_err();
        assert!(matches!(e, SessionError::Changed { .. }), "{e}");
        assert!(
            e.to_string().contains("did not exist when read here"),
            "{e}"
        );
        assert_eq!(fs::read(&path).unwrap(), theirs);
        // The first writer goes on (its stamp is the file's).
        first.labels.pop();
        let stamp2 = save_checked(&path, &first, Some(&stamp_first)).unwrap();
        assert_eq!(load_stamped(&path).unwrap().unwrap().1, stamp2);
        // A stale stamp is refused, with what changed.
        let e = save_checked(&path, &second, Some(&stamp_first)).unwrap_err();
        assert!(e.to_string().contains("bytes then"), "{e}");
        assert_eq!(load(&path).unwrap().unwrap().labels, first.labels);
        // The same bytes written by someone else are no change.
        fs::write(&path, first.to_json().unwrap()).unwrap();
        save_checked(&path, &first, Some(&stamp2)).unwrap();
        // No temporary file is left by a refused save.
        assert_eq!(
            leftovers(&dir.0),
            vec!["t.c3d.locoproof.json", "t.c3d.locoproof.json.bak"]
        );
    }

    /// A session that another program made unreadable after it was read here is a change: the
    /// save is refused and the file stays byte for byte.
    #[test]
    fn a_file_corrupted_since_it_was_read_is_not_overwritten() {
        let dir = TempDir::new("corrupted-since");
        let path = dir.0.join("t.c3d.locoproof.json");
        let stamp = save_checked(&path, &sample(), None).unwrap();
        let garbage = b"{\"version\": 1, \"labels\": [ oops";
        fs::write(&path, garbage).unwrap();
        let e = save_checked(&path, &sample(), Some(&stamp)).unwrap_err();
        assert!(matches!(e, SessionError::Changed { .. }), "{e}");
        assert_eq!(fs::read(&path).unwrap(), garbage);
        // Removed since: also a change (nothing is recreated behind the other's back).
        fs::remove_file(&path).unwrap();
        let e = save_checked(&path, &sample(), Some(&stamp)).unwrap_err();
        assert!(e.to_string().contains("removed"), "{e}");
        assert!(!path.exists());
    }

    #[test]
    fn mine_path_never_names_an_existing_file() {
        let dir = TempDir::new("mine");
        let path = dir.0.join("walking2.c3d.locoproof.json");
        let first = mine_path(&path);
        assert_eq!(first, dir.0.join("walking2.c3d.locoproof.mine.json"));
        fs::write(&first, b"x").unwrap();
        assert_eq!(
            mine_path(&path),
            dir.0.join("walking2.c3d.locoproof.mine-2.json")
        );
    }

    #[test]
    fn non_finite_times_are_not_written() {
        let dir = TempDir::new("nan");
        let path = dir.0.join("t.locoproof.json");
        let mut s = sample();
        s.labels[0].time_s = f64::NAN;
        assert!(save(&path, &s).is_err());
        assert!(!path.exists());
    }

    #[test]
    fn set_aside_renames_and_never_deletes() {
        let dir = TempDir::new("aside");
        let path = dir.0.join("t.locoproof.json");
        fs::write(&path, b"garbage").unwrap();
        let to = set_aside(&path).unwrap();
        assert!(!path.exists());
        assert_eq!(fs::read(&to).unwrap(), b"garbage");
    }

    #[test]
    fn c3d_event_names() {
        use GaitEvent::*;
        let cases = [
            ("Foot Strike", Side::Left, Some((HeelStrike, Foot::Left))),
            ("Foot Off", Side::Right, Some((ToeOff, Foot::Right))),
            ("Heel Strike", Side::Right, Some((HeelStrike, Foot::Right))),
            ("Toe Off", Side::Left, Some((ToeOff, Foot::Left))),
            ("LHS", Side::General, Some((HeelStrike, Foot::Left))),
            ("RHS", Side::General, Some((HeelStrike, Foot::Right))),
            ("LTO", Side::General, Some((ToeOff, Foot::Left))),
            ("RTO", Side::General, Some((ToeOff, Foot::Right))),
            ("RFO", Side::General, Some((ToeOff, Foot::Right))),
            ("HS", Side::Left, Some((HeelStrike, Foot::Left))),
            (
                "Left Foot Strike",
                Side::General,
                Some((HeelStrike, Foot::Left)),
            ),
            ("Right-Toe-Off", Side::General, Some((ToeOff, Foot::Right))),
            ("Foot Strike", Side::General, None),
            ("General", Side::Left, None),
            ("Event", Side::General, None),
            ("Heel Off", Side::Left, None),
        ];
        for (label, ctx, want) in cases {
            assert_eq!(classify_event(label, ctx), want, "{label} {ctx:?}");
        }
        let ev = |label: &str, context, time_s| Event {
            label: label.into(),
            context,
            time_s,
            frame: 0,
        };
        let (labels, skipped) = labels_from_events(&[
            ev("Foot Strike", Side::Left, 1.0),
            ev("Foot Off", Side::Left, 1.6),
            ev("Event", Side::General, 2.0),
        ]);
        assert_eq!(skipped, 1);
        assert_eq!(
            labels,
            vec![
                Label {
                    event: HeelStrike,
                    side: Foot::Left,
                    time_s: 1.0
                },
                Label {
                    event: ToeOff,
                    side: Foot::Left,
                    time_s: 1.6
                }
            ]
        );
    }
}
