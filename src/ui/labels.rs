//! The hand labels of the trial on screen: editing with undo and redo, saved after every change.
//!
//! Every change (add, remove, import, a finished drag, undo, redo) is written at once with the
//! atomic [`session::save`], so a crash loses nothing. A session file that exists but cannot be
//! read is never written over: labels made meanwhile stay in memory (and are shown as unsaved)
//! until the user sets the unreadable file aside or it reads again.
//!
//! Where the trial's folder cannot be written (a read-only share, a removed stick), the session
//! goes to the user data folder instead ([`fallback_path`]: `DATA/sessions/NAME-HASH.locoproof.json`,
//! the hash of the trial's full path), and the book says so ([`LabelBook::moved`]); a trial with
//! no session beside it reads the one there. A session file that starts with a UTF-8 byte-order
//! mark reads as well as one without.
//!
//! No egui here: the window calls these methods, and tests call them directly.

use std::path::{Path, PathBuf};

use crate::session::{self, Label, Session};

/// How many edits can be undone.
const UNDO_DEPTH: usize = 500;

pub struct LabelBook {
    pub session: Session,
    /// Where the session is saved; `None` when there is nowhere to save it (no data directory).
    pub path: Option<PathBuf>,
    /// The session file exists but could not be read (the message says why); it is kept as is
    /// and nothing is written over it.
    pub unreadable: Option<String>,
    /// Why the last save failed; the labels are then only in memory.
    pub save_error: Option<String>,
    /// The session file changed on disk since this book read or wrote it (another window or
    /// program): nothing is written until the user reloads theirs, keeps these labels aside or
    /// overwrites. The message says what changed.
    pub conflict: Option<String>,
    /// The file as this book last read or wrote it (`None`: there was no file).
    disk: Option<session::Stamp>,
    /// The labels in memory differ from the file.
    pub unsaved: bool,
    /// Where the session goes when [`Self::path`] cannot be written (the user data folder).
    pub fallback: Option<PathBuf>,
    /// Why the session is kept in the fallback rather than beside the trial.
    pub moved: Option<String>,
    undo: Vec<Vec<Label>>,
    redo: Vec<Vec<Label>>,
    /// A drag in progress: the labels before it started.
    moving: Option<Vec<Label>>,
}

impl LabelBook {
    /// The labels of `trial_name`, read from `path` if the file is there.
    pub fn open(path: Option<PathBuf>, trial_name: &str) -> LabelBook {
        LabelBook::with_fallback(path, None, trial_name)
    }

    /// The labels of `trial_name` from `path`, or, when there is no session there, from
    /// `fallback` (where they went when `path` could not be written); saves go to `fallback`
    /// when `path` cannot be written.
    pub fn with_fallback(
        path: Option<PathBuf>,
        fallback: Option<PathBuf>,
        trial_name: &str,
    ) -> LabelBook {
        let mut book = LabelBook {
            session: Session::new(trial_name),
            path,
            unreadable: None,
            save_error: None,
            conflict: None,
            disk: None,
            unsaved: false,
            fallback,
            moved: None,
            undo: Vec::new(),
            redo: Vec::new(),
            moving: None,
        };
        // A session beside the trial (a link to a file counts; a dangling link does not).
        let beside_exists = book.path.as_deref().is_some_and(Path::exists);
        if let Some(f) = book
            .fallback
            .clone()
            .filter(|f| f.exists() && !beside_exists)
        {
            book.path = Some(f);
            book.moved = Some(
                "found in the user data folder, where it went because the trial's folder could not be written"
                    .into(),
            );
        }
        book.read();
        book
    }

    /// (Re)reads the file; on success replaces the labels in memory (undoably if there were any).
    fn read(&mut self) {
        let Some(path) = &self.path else { return };
        match session::load_stamped(path) {
            Ok(Some((s, stamp))) => {
                self.session = s;
                self.disk = Some(stamp);
                self.unreadable = None;
                self.conflict = None;
                self.unsaved = false;
            }
            Ok(None) => {
                self.disk = None;
                self.unreadable = None;
            }
            Err(e) => {
                let bak = session::backup_path(path);
                let mut why =
                    format!("{e}. The file is kept as it is and nothing is written over it");
                if bak.exists() {
                    why += &format!("; the previous version is in {}", bak.display());
                }
                self.unreadable = Some(why);
            }
        }
    }

    /// Reads an unreadable file again (after the user repaired it). Labels made in the meantime
    /// are replaced by the file's if it now reads; that replacement can be undone.
    pub fn retry_read(&mut self) {
        let before = self.session.labels.clone();
        self.read();
        if self.unreadable.is_none() && before != self.session.labels && !before.is_empty() {
            self.push_undo(before);
        }
    }

    /// Renames the unreadable file to `….unreadable-SECONDS` and saves the labels in memory as
    /// a new session.
    pub fn set_aside_unreadable(&mut self) -> Result<PathBuf, String> {
        let Some(path) = self.path.clone() else {
            return Err("no session file".into());
        };
        let to = session::set_aside(&path).map_err(|e| e.to_string())?;
        self.unreadable = None;
        self.disk = None;
        self.save();
        Ok(to)
    }

    /// Conflict: the file's labels replace these (an undoable change), and saving goes on.
    pub fn reload_theirs(&mut self) {
        let mine = self.session.labels.clone();
        let Some(path) = self.path.clone() else {
            return;
        };
        match session::load_stamped(&path) {
            Ok(Some((s, stamp))) => {
                self.session = s;
                self.disk = Some(stamp);
            }
            Ok(None) => {
                // Theirs is gone: nothing to reload; mine will be written as a new file.
                self.disk = None;
                self.session.labels.clear();
            }
            Err(_) => {
                // Theirs is unreadable now: that file is kept as it is, as on opening.
                self.conflict = None;
                self.read();
                return;
            }
        }
        self.conflict = None;
        self.unsaved = false;
        self.save_error = None;
        if mine != self.session.labels {
            self.push_undo(mine);
        }
    }

    /// Conflict: these labels are written to [`session::mine_path`] beside the session (never
    /// over an earlier copy), then the file's labels are read as by [`Self::reload_theirs`].
    /// Returns where mine went.
    pub fn keep_mine_aside(&mut self) -> Result<PathBuf, String> {
        let Some(path) = self.path.clone() else {
            return Err("no session file".into());
        };
        let to = session::mine_path(&path);
        session::save_checked(&to, &self.session, None).map_err(|e| e.to_string())?;
        self.reload_theirs();
        Ok(to)
    }

    /// Conflict: these labels are written over the file as it is now (its previous content is
    /// kept as `.bak`, as at every save).
    pub fn overwrite(&mut self) {
        let Some(path) = self.path.clone() else {
            return;
        };
        match session::stamp(&path) {
            Ok(now) => {
                self.disk = now;
                self.conflict = None;
                self.save();
            }
            Err(e) => self.save_error = Some(e.to_string()),
        }
    }

    pub fn labels(&self) -> &[Label] {
        &self.session.labels
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Adds a label unless the same event of the same foot is already within `tolerance_s`.
    pub fn add(&mut self, label: Label, tolerance_s: f64) -> bool {
        if self.has_near(&label, tolerance_s) {
            return false;
        }
        let before = self.session.labels.clone();
        self.session.labels.push(label);
        self.changed(before);
        true
    }

    fn has_near(&self, label: &Label, tolerance_s: f64) -> bool {
        self.session.labels.iter().any(|l| {
            l.event == label.event
                && l.side == label.side
                && (l.time_s - label.time_s).abs() <= tolerance_s
        })
    }

    /// Removes the label nearest to `time_s` (any foot, any event).
    pub fn remove_nearest(&mut self, time_s: f64) -> Option<Label> {
        let (i, _) = self.session.labels.iter().enumerate().min_by(|a, b| {
            (a.1.time_s - time_s)
                .abs()
                .total_cmp(&(b.1.time_s - time_s).abs())
        })?;
        let before = self.session.labels.clone();
        let removed = self.session.labels.remove(i);
        self.changed(before);
        Some(removed)
    }

    /// Adds the labels that are not already there (same event and foot within `tolerance_s`),
    /// as one undoable change. Returns how many were added.
    pub fn import(&mut self, labels: &[Label], tolerance_s: f64) -> usize {
        let before = self.session.labels.clone();
        let mut added = 0;
        for l in labels {
            if !self.has_near(l, tolerance_s) {
                self.session.labels.push(*l);
                added += 1;
            }
        }
        if added > 0 {
            self.changed(before);
        }
        added
    }

    /// Replaces every label by `labels`, as one undoable change. Returns whether anything
    /// changed.
    pub fn replace_all(&mut self, labels: &[Label]) -> bool {
        if self.session.labels == labels {
            return false;
        }
        let before = std::mem::replace(&mut self.session.labels, labels.to_vec());
        self.changed(before);
        true
    }

    /// The index of the label nearest to `time_s` (any foot, any event).
    pub fn nearest(&self, time_s: f64) -> Option<usize> {
        self.session
            .labels
            .iter()
            .enumerate()
            .min_by(|a, b| {
                (a.1.time_s - time_s)
                    .abs()
                    .total_cmp(&(b.1.time_s - time_s).abs())
            })
            .map(|(i, _)| i)
    }

    /// Moves label `index` to `time_s` as one undoable change, saved (a key's nudge).
    pub fn move_label(&mut self, index: usize, time_s: f64) -> bool {
        self.begin_move();
        self.move_to(index, time_s);
        self.end_move()
    }

    /// Gives the force-plate contact of `series` from `start_s` to `end_s` the user's `choice`
    /// (`None`: automatic again), and saves. The choices are not on the labels' undo list:
    /// choosing Auto is the way back.
    pub fn set_plate_choice(
        &mut self,
        series: &str,
        start_s: f64,
        end_s: f64,
        choice: Option<session::PlateChoice>,
    ) {
        self.session
            .plates
            .retain(|p| !p.applies_to(series, start_s, end_s));
        if let Some(foot) = choice {
            self.session.plates.push(session::PlateAssignment {
                series: series.to_string(),
                start_s,
                end_s,
                foot,
            });
        }
        self.save();
    }

    /// Starts moving a label (a drag): the whole drag is one undoable change.
    pub fn begin_move(&mut self) {
        if self.moving.is_none() {
            self.moving = Some(self.session.labels.clone());
        }
    }

    /// Moves label `index` to `time_s` during a drag (saved when the drag ends).
    pub fn move_to(&mut self, index: usize, time_s: f64) {
        if self.moving.is_none() {
            self.begin_move();
        }
        if let Some(l) = self.session.labels.get_mut(index) {
            if time_s.is_finite() {
                l.time_s = time_s;
            }
        }
    }

    /// Ends a drag: saves, and records one undo step if anything moved.
    /// Returns whether anything moved.
    pub fn end_move(&mut self) -> bool {
        if let Some(before) = self.moving.take() {
            if before != self.session.labels {
                self.changed(before);
                return true;
            }
        }
        false
    }

    pub fn undo(&mut self) -> bool {
        let Some(prev) = self.undo.pop() else {
            return false;
        };
        let now = std::mem::replace(&mut self.session.labels, prev);
        self.redo.push(now);
        self.save();
        true
    }

    pub fn redo(&mut self) -> bool {
        let Some(next) = self.redo.pop() else {
            return false;
        };
        let now = std::mem::replace(&mut self.session.labels, next);
        self.undo.push(now);
        self.save();
        true
    }

    fn push_undo(&mut self, before: Vec<Label>) {
        self.undo.push(before);
        if self.undo.len() > UNDO_DEPTH {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    fn changed(&mut self, before: Vec<Label>) {
        self.push_undo(before);
        self.save();
    }

    /// Writes the session now (unless its file is unreadable, it changed on disk since it was
    /// read here, or there is nowhere to write).
    pub fn save(&mut self) {
        self.unsaved = true;
        if self.unreadable.is_some() || self.conflict.is_some() {
            return;
        }
        let Some(path) = &self.path else { return };
        // The data directory of the embedded sample may not exist yet.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.exists() {
                if let Err(e) = std::fs::create_dir_all(dir) {
                    self.save_error = Some(format!("cannot create {}: {e}", dir.display()));
                    return;
                }
            }
        }
        match session::save_checked(path, &self.session, self.disk.as_ref()) {
            Ok(stamp) => {
                self.disk = Some(stamp);
                self.unsaved = false;
                self.save_error = None;
            }
            Err(e @ session::SessionError::Changed { .. }) => self.conflict = Some(e.to_string()),
            Err(e) => {
                let why = e.to_string();
                match self
                    .fallback
                    .clone()
                    .filter(|f| Some(f) != self.path.as_ref())
                {
                    Some(f) => self.save_to_fallback(f, why),
                    None => self.save_error = Some(why),
                }
            }
        }
    }

    /// The trial's folder cannot be written (`why`): the session goes to the user data folder,
    /// and stays there.
    fn save_to_fallback(&mut self, f: PathBuf, why: String) {
        if let Some(dir) = f.parent() {
            if let Err(e) = std::fs::create_dir_all(dir) {
                self.save_error = Some(format!("{why}; and cannot create {}: {e}", dir.display()));
                return;
            }
        }
        // The fallback as it is now: it is this trial's own file in the user data folder, read
        // when the trial had no session beside it.
        let now = match session::stamp(&f) {
            Ok(s) => s,
            Err(e) => {
                self.save_error = Some(format!("{why}; and in the user data folder: {e}"));
                return;
            }
        };
        match session::save_checked(&f, &self.session, now.as_ref()) {
            Ok(stamp) => {
                self.disk = Some(stamp);
                self.moved = Some(format!("the trial's folder cannot be written ({why})"));
                self.path = Some(f);
                self.unsaved = false;
                self.save_error = None;
            }
            Err(e) => {
                self.save_error = Some(format!("{why}; and in the user data folder: {e}"));
            }
        }
    }

    /// Writes a copy of the session to `to` (Save labels as…); the book keeps saving where it
    /// did.
    pub fn save_copy(&self, to: &Path) -> Result<(), String> {
        let mut s = self.session.clone();
        session::sort_labels(&mut s.labels);
        session::save(to, &s).map_err(|e| e.to_string())
    }

    /// The labels as CSV: `time_s,foot,event` in time order.
    pub fn csv(&self) -> String {
        let mut out = String::from("time_s,foot,event\n");
        for l in self.session.sorted_labels() {
            out += &format!("{},{},{}\n", l.time_s, l.side.name(), l.event.name());
        }
        out
    }

    /// Labels that are only in memory (their session file was unreadable, or a save failed),
    /// written to `SESSION.unsaved-SECONDS` beside the session so that closing the trial does
    /// not lose them. `None` when there is nothing to rescue.
    pub fn rescue(&self) -> Option<Result<PathBuf, String>> {
        if !self.unsaved || self.session.labels.is_empty() {
            return None;
        }
        let Some(path) = &self.path else {
            return Some(Err(format!(
                "{} of {} not saved (no data directory)",
                super::count(self.session.labels.len(), "label", None),
                self.session.trial
            )));
        };
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let mut name = path.as_os_str().to_os_string();
        name.push(format!(".unsaved-{secs}"));
        let to = PathBuf::from(name);
        Some(
            session::save(&to, &self.session)
                .map(|()| to)
                .map_err(|e| e.to_string()),
        )
    }

    /// One line on where the labels are and whether they are saved.
    pub fn status(&self) -> String {
        let where_ = self.path.as_deref().map_or_else(
            || "no session file (no data directory)".to_string(),
            |p: &Path| p.display().to_string(),
        );
        if self.unreadable.is_some() {
            format!("NOT SAVED: the session {where_} is unreadable")
        } else if self.conflict.is_some() {
            format!("NOT SAVED: the session {where_} was changed by another window or program")
        } else if let (Some(why), None) = (&self.moved, &self.save_error) {
            let state = if self.unsaved { "not saved" } else { "saved" };
            format!("{state} in the user data folder: {where_} ({why})")
        } else if let Some(e) = &self.save_error {
            format!("NOT SAVED: {e}")
        } else if self.unsaved {
            format!("not saved: {where_}")
        } else if self.path.as_deref().is_some_and(Path::exists) {
            format!("saved in {where_}")
        } else {
            format!("session: {where_} (written at the first label)")
        }
    }
}

/// [`session::load`], accepting a UTF-8 byte-order mark at the start of the file (as some
/// editors on Windows write it).
pub fn load_accepting_bom(path: &Path) -> Result<Option<Session>, session::SessionError> {
    const BOM: &[u8] = b"\xEF\xBB\xBF";
    match std::fs::read(path) {
        Ok(bytes) if bytes.starts_with(BOM) => match std::str::from_utf8(&bytes[BOM.len()..]) {
            Ok(text) => session::parse(path, text).map(Some),
            // Not UTF-8 after the mark: the reader's own message.
            Err(_) => session::load(path),
        },
        _ => session::load(path),
    }
}

/// Where the session of the trial at `trial_path` goes in the user data folder `data_dir` when
/// the trial's folder cannot be written: `DATA/sessions/NAME-HASH.locoproof.json`, HASH the
/// FNV-1a hash of the trial's full path (so that two trials of the same name do not meet).
pub fn fallback_path(data_dir: &Path, trial_path: &Path) -> PathBuf {
    let full = std::fs::canonicalize(trial_path).unwrap_or_else(|_| trial_path.to_path_buf());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in full.as_os_str().as_encoded_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    let name = trial_path
        .file_name()
        .map_or_else(|| "trial".into(), |n| n.to_string_lossy().into_owned());
    data_dir
        .join("sessions")
        .join(format!("{name}-{h:016x}{}", session::SUFFIX))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::{Foot, GaitEvent};

    fn hs(side: Foot, time_s: f64) -> Label {
        Label {
            event: GaitEvent::HeelStrike,
            side,
            time_s,
        }
    }

    fn temp_session(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("locoproof-book-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("t.c3d.locoproof.json")
    }

    #[test]
    fn edits_undo_redo_and_every_change_is_saved() {
        let path = temp_session("edits");
        let mut b = LabelBook::open(Some(path.clone()), "t.c3d");
        assert!(!path.exists(), "nothing written before the first change");
        assert!(b.add(hs(Foot::Left, 1.0), 0.002));
        assert!(!b.add(hs(Foot::Left, 1.001), 0.002), "duplicate refused");
        assert!(b.add(hs(Foot::Right, 1.5), 0.002));
        let on_disk = || session::load(&path).unwrap().unwrap().labels.len();
        assert_eq!(on_disk(), 2);
        assert_eq!(b.remove_nearest(1.4).unwrap().side, Foot::Right);
        assert_eq!(on_disk(), 1);
        assert!(b.undo());
        assert_eq!(on_disk(), 2);
        assert!(b.redo());
        assert_eq!(on_disk(), 1);
        // A drag is one undo step, saved when it ends.
        b.begin_move();
        b.move_to(0, 1.1);
        b.move_to(0, 1.2);
        b.end_move();
        assert_eq!(session::load(&path).unwrap().unwrap().labels[0].time_s, 1.2);
        assert!(b.undo());
        assert_eq!(b.labels()[0].time_s, 1.0);
        assert!(!b.unsaved);
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }

    /// The session of a copy of walking2.c3d in a fresh folder.
    fn walking2_session(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("locoproof-two-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let trial = dir.join("walking2.c3d");
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d"),
            &trial,
        )
        .unwrap();
        session::path_beside(&trial).unwrap()
    }

    fn on_disk(path: &Path) -> Vec<Label> {
        session::load(path).unwrap().unwrap().sorted_labels()
    }

    /// Two windows on one trial: the second's save is refused (and says so) while the first's
    /// labels stay on disk; "keep mine" writes the second's beside it and reads the first's;
    /// "overwrite" replaces the file (the previous kept as .bak); "reload theirs" can be undone.
    #[test]
    fn two_books_on_one_session_the_second_save_is_asked() {
        let path = walking2_session("two");
        let mut a = LabelBook::open(Some(path.clone()), "walking2.c3d");
        let mut b = LabelBook::open(Some(path.clone()), "walking2.c3d");
        assert!(a.add(hs(Foot::Left, 1.0), 0.002));
        assert!(b.add(hs(Foot::Right, 2.0), 0.002));
        let conflict = b.conflict.clone().expect("the second save is refused");
        assert!(conflict.contains("changed on disk"), "{conflict}");
        assert!(b.unsaved);
        assert!(b.status().starts_with("NOT SAVED"), "{}", b.status());
        assert_eq!(on_disk(&path), vec![hs(Foot::Left, 1.0)]);
        // Further edits in the second window write nothing either.
        assert!(b.add(hs(Foot::Right, 2.5), 0.002));
        assert_eq!(on_disk(&path), vec![hs(Foot::Left, 1.0)]);

        let mine = b.keep_mine_aside().unwrap();
        assert_eq!(
            mine.file_name().unwrap(),
            "walking2.c3d.locoproof.mine.json"
        );
        assert_eq!(
            on_disk(&mine),
            vec![hs(Foot::Right, 2.0), hs(Foot::Right, 2.5)]
        );
        assert_eq!(b.labels(), &[hs(Foot::Left, 1.0)]);
        assert!(b.conflict.is_none() && !b.unsaved);
        // The second window goes on saving on top of the first's labels.
        assert!(b.add(hs(Foot::Right, 3.0), 0.002));
        assert!(b.conflict.is_none());
        assert_eq!(
            on_disk(&path),
            vec![hs(Foot::Left, 1.0), hs(Foot::Right, 3.0)]
        );

        // Now the first is behind: refused, then overwrites.
        assert!(a.add(hs(Foot::Left, 4.0), 0.002));
        assert!(a.conflict.is_some());
        assert_eq!(
            on_disk(&path),
            vec![hs(Foot::Left, 1.0), hs(Foot::Right, 3.0)]
        );
        a.overwrite();
        assert!(a.conflict.is_none() && !a.unsaved, "{:?}", a.save_error);
        assert_eq!(
            on_disk(&path),
            vec![hs(Foot::Left, 1.0), hs(Foot::Left, 4.0)]
        );
        assert_eq!(
            on_disk(&session::backup_path(&path)),
            vec![hs(Foot::Left, 1.0), hs(Foot::Right, 3.0)]
        );

        // The second is behind in turn: reload theirs, and undo brings its labels back.
        assert!(b.add(hs(Foot::Right, 5.0), 0.002));
        assert!(b.conflict.is_some());
        b.reload_theirs();
        assert_eq!(b.labels(), &[hs(Foot::Left, 1.0), hs(Foot::Left, 4.0)]);
        assert!(b.conflict.is_none());
        assert!(b.undo());
        assert_eq!(
            b.session.sorted_labels(),
            vec![
                hs(Foot::Left, 1.0),
                hs(Foot::Right, 3.0),
                hs(Foot::Right, 5.0)
            ]
        );
        // That undo is a save on top of the file b just read: written.
        assert!(b.conflict.is_none() && !b.unsaved);
        assert_eq!(on_disk(&path), b.session.sorted_labels());
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }

    /// A session made unreadable by another program after the window read it: the save is
    /// refused, the file stays byte for byte, and reloading says it is unreadable (still never
    /// written over).
    #[test]
    fn a_session_corrupted_meanwhile_is_reported_and_left_as_is() {
        let path = walking2_session("corrupt");
        let mut b = LabelBook::open(Some(path.clone()), "walking2.c3d");
        assert!(b.add(hs(Foot::Left, 1.0), 0.002));
        let garbage = b"{\"version\": 1, \"labels\": [ oops";
        std::fs::write(&path, garbage).unwrap();
        assert!(b.add(hs(Foot::Left, 2.0), 0.002));
        assert!(b.conflict.is_some());
        assert_eq!(std::fs::read(&path).unwrap(), garbage);
        b.reload_theirs();
        let why = b.unreadable.clone().expect("said unreadable");
        assert!(why.contains("not a valid session file"), "{why}");
        assert!(b.add(hs(Foot::Left, 3.0), 0.002));
        b.overwrite();
        assert_eq!(std::fs::read(&path).unwrap(), garbage);
        assert_eq!(b.labels().len(), 3);
        assert!(b.unsaved);
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }

    #[test]
    fn an_unreadable_session_is_never_written_until_set_aside() {
        let path = temp_session("unreadable");
        std::fs::write(&path, b"not json").unwrap();
        let mut b = LabelBook::open(Some(path.clone()), "t.c3d");
        assert!(b.unreadable.is_some());
        assert!(b.add(hs(Foot::Left, 1.0), 0.002));
        assert!(b.unsaved);
        assert_eq!(std::fs::read(&path).unwrap(), b"not json");
        let rescued = b.rescue().unwrap().unwrap();
        assert_eq!(session::load(&rescued).unwrap().unwrap().labels.len(), 1);
        std::fs::remove_file(&rescued).unwrap();
        let aside = b.set_aside_unreadable().unwrap();
        assert_eq!(std::fs::read(&aside).unwrap(), b"not json");
        assert_eq!(session::load(&path).unwrap().unwrap().labels.len(), 1);
        assert!(!b.unsaved);
        assert!(b.rescue().is_none(), "nothing to rescue once saved");
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }
}
