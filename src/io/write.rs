//! Writing files so that nothing the user had is lost: the one atomic writer of the program
//! (every command's outputs, the window's exports, session files).
//!
//! How [`write_atomic_with`] writes `path`:
//! - A destination that exists must be a regular file (a symlink is followed to its target, which
//!   must be a regular file): a device, a directory or a FIFO is refused, never replaced.
//! - The bytes go to a temporary file beside the destination (`.NAME.locoproof-tmp-PID-N`), which
//!   is flushed to the disk (`fsync`), given the destination's permissions, renamed over the
//!   destination, and the directory is flushed so that the rename itself survives a crash.
//! - A failure at any step removes the temporary file and leaves the destination as it was.
//! - Temporary files of this tool left beside the destination by a process that no longer runs
//!   (a `kill -9`) are removed first.
//!
//! [`StreamFile`] writes a file record by record (a survey's rows) to `NAME.locoproof-partial`,
//! renamed over the destination at the end: an interrupted command keeps what it had done.
//!
//! [`replace_input_keeping_backup`] is the one deliberate write onto a file a trial was read
//! from (the window's "write events into this C3D", after the user confirmed it): the file as it
//! is is first copied to a backup that did not exist ([`backup_for`]: never an existing file),
//! flushed, and only then replaced atomically as above. No command calls it.
//!
//! [`refuse_inputs`] checks, before anything is written, that no output of a command is one of
//! its inputs (same canonical path, or the same file by device and inode). The list of inputs is
//! made in one place, `model::pipeline::files_read_with` (what reading, modelling and analysing a
//! trial may open beside it), to which each command adds the files its options name.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use thiserror::Error;

/// Why a file could not be written. The destination is untouched in every case.
#[derive(Debug, Error)]
pub enum WriteError {
    #[error("{path}: {what}: {cause}")]
    Io {
        path: PathBuf,
        what: &'static str,
        cause: io::Error,
    },
    #[error("{path}: not a regular file ({kind}); locoproof writes only regular files")]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("{path}: the output path has no file name")]
    NoFileName { path: PathBuf },
    #[error("{output}: this output is also an input of the command ({input}); choose another path, nothing was written")]
    IsInput { output: PathBuf, input: PathBuf },
}

/// The [`WriteError::Io`] of a step (`what`) on `path`, from its cause.
fn io_error(path: &Path, what: &'static str) -> impl FnOnce(io::Error) -> WriteError {
    let path = path.to_path_buf();
    move |cause| WriteError::Io { path, what, cause }
}

const TMP_TAG: &str = ".locoproof-tmp-";

/// Writes `bytes` to `path` atomically (see the module documentation).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes), |_| Ok(()))
}

/// Writes `path` atomically with the content `fill` streams into a buffered writer;
/// `before_rename` runs once the temporary file is complete and flushed, just before it replaces
/// the destination (the session writer keeps its backup there).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    before_rename: impl FnOnce(&Path) -> io::Result<()>,
) -> Result<(), WriteError> {
    let dest = destination(path)?;
    let name = dest.file_name().ok_or_else(|| WriteError::NoFileName {
        path: path.to_path_buf(),
    })?;
    let dir = dest
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    remove_stale_temporaries(&dir, &name.to_string_lossy());
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let tmp = dir.join(format!(
        ".{}{TMP_TAG}{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let err = |what: &'static str| io_error(path, what);
    let result = (|| {
        let file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(err("cannot create a temporary file beside it"))?;
        let flusher = Flusher::default();
        std::thread::scope(|scope| {
            let mut w =
                io::BufWriter::with_capacity(1 << 16, FlushingFile::new(&file, scope, &flusher));
            fill(&mut w)?;
            w.into_inner().map_err(|e| e.into_error()).map(drop)
        })
        .map_err(err("cannot write"))?;
        replace(file, &tmp, &dest, path, before_rename)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The end of every write: `file` (complete at `tmp`) takes the destination's permissions, is
/// flushed to the disk and renamed over `dest`; the directory is flushed so that the rename
/// survives a crash. `path` is the name the user gave, for the messages.
fn replace(
    file: fs::File,
    tmp: &Path,
    dest: &Path,
    path: &Path,
    before_rename: impl FnOnce(&Path) -> io::Result<()>,
) -> Result<(), WriteError> {
    let err = |what: &'static str| io_error(path, what);
    if let Ok(meta) = fs::metadata(dest) {
        file.set_permissions(meta.permissions())
            .map_err(err("cannot keep its permissions"))?;
    }
    file.sync_all().map_err(err("cannot flush to the disk"))?;
    drop(file);
    before_rename(dest).map_err(err("cannot prepare the replacement"))?;
    fs::rename(tmp, dest).map_err(err("cannot replace it"))?;
    let dir = dest
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let Ok(d) = fs::File::open(dir) {
        // Make the rename durable; not every platform can open a directory (best effort).
        let _ = d.sync_all();
    }
    Ok(())
}

/// Where [`StreamFile`] writes `path` while it is made: `NAME.locoproof-partial` beside the
/// file that will be replaced (the target of a symlink). Commands check it against their inputs
/// as they check `path`.
pub fn partial_path(path: &Path) -> PathBuf {
    let dest = destination(path).unwrap_or_else(|_| path.to_path_buf());
    let mut name = dest.file_name().unwrap_or_default().to_os_string();
    name.push(PARTIAL_TAG);
    dest.with_file_name(name)
}

const PARTIAL_TAG: &str = ".locoproof-partial";

/// A file written as it is made, record by record (the rows of a survey): each record goes to
/// [`partial_path`] and is handed to the system at once, so that an interrupted command (Ctrl-C,
/// a kill, a crash) leaves every finished record there; [`StreamFile::finish`] flushes it to the
/// disk and renames it over the destination, which stays as it was until then. A partial file
/// left by an interrupted run is replaced by the next; anything else of that name (a link, a
/// pipe, a directory) is refused. Nothing is removed on failure: what was done is kept.
pub struct StreamFile {
    path: PathBuf,
    dest: PathBuf,
    partial: PathBuf,
    out: io::BufWriter<fs::File>,
}

impl StreamFile {
    /// Starts writing `path` (its destination checked as [`write_atomic_with`] checks it).
    pub fn create(path: &Path) -> Result<StreamFile, WriteError> {
        let dest = destination(path)?;
        if dest.file_name().is_none() {
            return Err(WriteError::NoFileName {
                path: path.to_path_buf(),
            });
        }
        let partial = partial_path(&dest);
        let io_err = |what: &'static str| {
            let p = partial.clone();
            move |cause| WriteError::Io {
                path: p,
                what,
                cause,
            }
        };
        match fs::symlink_metadata(&partial) {
            Ok(m) if m.file_type().is_file() => fs::remove_file(&partial)
                .map_err(io_err("cannot replace an earlier partial file"))?,
            Ok(m) => {
                return Err(WriteError::NotRegular {
                    path: partial.clone(),
                    kind: kind_of(&m),
                })
            }
            Err(_) => {}
        }
        // `create_new` never follows a link put there since.
        let file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&partial)
            .map_err(io_err("cannot create the partial file"))?;
        Ok(StreamFile {
            path: path.to_path_buf(),
            dest,
            partial,
            out: io::BufWriter::with_capacity(1 << 16, file),
        })
    }

    /// Where the records are until [`StreamFile::finish`].
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Appends one record and hands it to the system (it survives the process, not a power cut).
    pub fn append(&mut self, bytes: &[u8]) -> Result<(), WriteError> {
        self.out
            .write_all(bytes)
            .and_then(|()| self.out.flush())
            .map_err(|cause| WriteError::Io {
                path: self.partial.clone(),
                what: "cannot write",
                cause,
            })
    }

    /// Flushes the records to the disk and puts the file in place of the destination.
    pub fn finish(self) -> Result<(), WriteError> {
        let file = self.out.into_inner().map_err(|e| WriteError::Io {
            path: self.partial.clone(),
            what: "cannot write",
            cause: e.into_error(),
        })?;
        replace(file, &self.partial, &self.dest, &self.path, |_| Ok(()))
    }
}

/// The file that will be replaced: `path`, or the target of a symlink, which must be a regular
/// file when it exists.
fn destination(path: &Path) -> Result<PathBuf, WriteError> {
    let link = fs::symlink_metadata(path);
    let dest = match &link {
        Ok(m) if m.file_type().is_symlink() => match fs::canonicalize(path) {
            Ok(target) => target,
            // A dangling link: write where it points, as other tools do.
            Err(_) => {
                let target = fs::read_link(path).map_err(|cause| WriteError::Io {
                    path: path.to_path_buf(),
                    what: "cannot read the symlink",
                    cause,
                })?;
                path.parent().unwrap_or(Path::new(".")).join(target)
            }
        },
        _ => path.to_path_buf(),
    };
    match fs::metadata(&dest) {
        Ok(m) if m.is_file() => Ok(dest),
        Ok(m) => Err(WriteError::NotRegular {
            path: path.to_path_buf(),
            kind: kind_of(&m),
        }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(dest),
        Err(cause) => Err(WriteError::Io {
            path: path.to_path_buf(),
            what: "cannot look at it",
            cause,
        }),
    }
}

fn kind_of(m: &fs::Metadata) -> &'static str {
    if m.is_dir() {
        return "a directory";
    }
    if m.file_type().is_symlink() {
        return "a symlink";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

/// Removes `.NAME.locoproof-tmp-PID-N` files beside `NAME` whose process no longer runs.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let prefix = format!(".{name}{TMP_TAG}");
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        // Without /proc, keep the file: a live writer's temporary must never be removed.
        true
    }
}

/// Where [`replace_input_keeping_backup`] keeps the file as it was: `NAME.locoproof.bak`
/// beside it, else (that name taken) `NAME.locoproof.2.bak`, `NAME.locoproof.3.bak` … (the first
/// free name; `None` past 9999 backups).
pub fn backup_for(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_string_lossy().into_owned();
    (1..10_000)
        .map(|k| {
            let file = if k == 1 {
                format!("{name}.locoproof.bak")
            } else {
                format!("{name}.locoproof.{k}.bak")
            };
            path.with_file_name(file)
        })
        .find(|p| fs::symlink_metadata(p).is_err())
}

/// Replaces `path`, an input the user chose to change in place, by `bytes`: its current bytes
/// are first written to a new backup ([`backup_for`], created so that an existing file is never
/// written over: a name taken meanwhile moves on to the next) and flushed to the disk, then
/// `bytes` replace it atomically ([`write_atomic`]). Returns the backup's path. On any failure
/// the file is as it was (and a backup made stays).
pub fn replace_input_keeping_backup(path: &Path, bytes: &[u8]) -> Result<PathBuf, WriteError> {
    let dest = destination(path)?;
    let err = |what: &'static str| io_error(path, what);
    let old = fs::read(&dest).map_err(err("cannot read it to keep a backup"))?;
    let backup = loop {
        let Some(b) = backup_for(&dest) else {
            return Err(WriteError::Io {
                path: path.to_path_buf(),
                what: "no free backup name",
                cause: io::Error::from(io::ErrorKind::AlreadyExists),
            });
        };
        match fs::OpenOptions::new().write(true).create_new(true).open(&b) {
            Ok(mut f) => {
                f.write_all(&old)
                    .and_then(|()| f.sync_all())
                    .map_err(err("cannot write its backup"))?;
                break b;
            }
            // Taken meanwhile: the next name.
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(err("cannot create its backup")(e)),
        }
    };
    write_atomic(&dest, bytes)?;
    Ok(backup)
}

/// The same file? By canonical path, else by device and inode.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (fs::canonicalize(a), fs::canonicalize(b)) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses a command whose output would overwrite one of its inputs.
pub fn refuse_inputs<'a>(
    outputs: impl IntoIterator<Item = &'a Path>,
    inputs: &[impl AsRef<Path>],
) -> Result<(), WriteError> {
    for out in outputs {
        for input in inputs.iter().map(AsRef::as_ref) {
            if same_file(out, input) {
                return Err(WriteError::IsInput {
                    output: out.to_path_buf(),
                    input: input.to_path_buf(),
                });
            }
        }
    }
    Ok(())
}

/// A file whose data goes to the disk while it is written: past each 32 MiB, a thread of its
/// own flushes what was written so far (`fdatasync`), so that the fsync that ends a large file
/// (an hour's JSON is hundreds of MB) waits for its last part only. A disk behind a virtual
/// machine writes to stable storage only when asked (asking the kernel to start writeback early
/// left 1.1–1.4 s of the hour's 673 MB JSON for the final fsync); the flusher mostly waits on the
/// disk, so it takes little from the threads that make the bytes. Small files never start it.
struct FlushingFile<'scope, 'env> {
    file: &'env fs::File,
    scope: &'scope std::thread::Scope<'scope, 'env>,
    flusher: &'env Flusher,
    started: bool,
    written: u64,
    told: u64,
}

/// What the flushing thread is told: the bytes written so far, and whether the file is done.
#[derive(Default)]
struct Flusher {
    state: std::sync::Mutex<(u64, bool)>,
    wake: std::sync::Condvar,
}

impl Flusher {
    const CHUNK: u64 = 32 << 20;

    fn tell(&self, written: u64, done: bool) {
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        *st = (written, done || st.1);
        self.wake.notify_one();
    }

    /// Flushes the file each time more has been written than was flushed, until it is done.
    /// Errors are left to the final `fsync`, which reports them.
    fn run(&self, file: &fs::File) {
        let mut flushed = 0;
        loop {
            let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
            while !st.1 && st.0 == flushed {
                st = self.wake.wait(st).unwrap_or_else(|e| e.into_inner());
            }
            let (written, done) = *st;
            drop(st);
            if done {
                return;
            }
            let _ = file.sync_data();
            flushed = written;
        }
    }
}

impl<'scope, 'env> FlushingFile<'scope, 'env> {
    fn new(
        file: &'env fs::File,
        scope: &'scope std::thread::Scope<'scope, 'env>,
        flusher: &'env Flusher,
    ) -> Self {
        FlushingFile {
            file,
            scope,
            flusher,
            started: false,
            written: 0,
            told: 0,
        }
    }
}

impl Write for FlushingFile<'_, '_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = (&mut &*self.file).write(buf)?;
        self.written += n as u64;
        if self.written - self.told >= Flusher::CHUNK {
            if !self.started {
                let (file, flusher) = (self.file, self.flusher);
                // If the flusher cannot start, the final fsync does all the flushing.
                self.started = std::thread::Builder::new()
                    .name("locoproof-flush".into())
                    .spawn_scoped(self.scope, move || flusher.run(file))
                    .is_ok();
            }
            self.flusher.tell(self.written, false);
            self.told = self.written;
        }
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Drop for FlushingFile<'_, '_> {
    fn drop(&mut self) {
        // Done (written whole, or failed): the flusher stops, and the scope joins it.
        self.flusher.tell(self.written, true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "locoproof-write-{name}-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        fs::create_dir_all(&d).unwrap();
        d
    }

    /// A failure half-way keeps the old file and leaves no temporary.
    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let d = scratch("fail");
        let p = d.join("out.json");
        fs::write(&p, "old").unwrap();
        let r = write_atomic_with(
            &p,
            |w| {
                w.write_all(b"half")?;
                Err(io::Error::other("disk full"))
            },
            |_| Ok(()),
        );
        assert!(r.is_err());
        assert_eq!(fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(&d).unwrap();
    }

    /// A file long enough to start the flushing thread is written whole, and one that fails
    /// past that point leaves the old file and no temporary (the thread stops either way).
    #[test]
    fn a_large_file_is_flushed_while_written() {
        let d = scratch("large");
        let p = d.join("out.bin");
        let block: Vec<u8> = (0..1 << 20).map(|i| (i % 251) as u8).collect();
        let blocks = (Flusher::CHUNK as usize >> 20) * 2 + 3;
        write_atomic_with(
            &p,
            |w| (0..blocks).try_for_each(|_| w.write_all(&block)),
            |_| Ok(()),
        )
        .unwrap();
        let back = fs::read(&p).unwrap();
        assert_eq!(back.len(), blocks << 20);
        assert!(back.chunks(1 << 20).all(|c| c == block.as_slice()));
        let r = write_atomic_with(
            &p,
            |w| {
                (0..blocks).try_for_each(|_| w.write_all(&block))?;
                Err(io::Error::other("disk full"))
            },
            |_| Ok(()),
        );
        assert!(r.is_err());
        assert_eq!(fs::metadata(&p).unwrap().len(), (blocks << 20) as u64);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(&d).unwrap();
    }

    /// A directory or a device is refused, not replaced.
    #[test]
    fn only_regular_files_are_replaced() {
        let d = scratch("kinds");
        let e = write_atomic(&d, b"x").unwrap_err();
        assert!(matches!(e, WriteError::NotRegular { .. }), "{e}");
        #[cfg(target_os = "linux")]
        {
            let e = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
            assert!(e.to_string().contains("a device"), "{e}");
        }
        fs::remove_dir_all(&d).unwrap();
    }

    /// A symlink to a file: the target is written and the link stays a link; the mode is kept.
    #[cfg(unix)]
    #[test]
    fn symlinks_and_modes_survive() {
        use std::os::unix::fs::PermissionsExt;
        let d = scratch("link");
        let target = d.join("target.csv");
        fs::write(&target, "old").unwrap();
        fs::set_permissions(&target, fs::Permissions::from_mode(0o640)).unwrap();
        let link = d.join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        let mode = fs::metadata(&target).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        fs::remove_dir_all(&d).unwrap();
    }

    /// A temporary left by a killed process is removed on the next write; one of a live
    /// process is not.
    #[cfg(target_os = "linux")]
    #[test]
    fn stale_temporaries_are_cleaned() {
        let d = scratch("stale");
        let p = d.join("grf.png");
        // PID 0 never names a user process under /proc.
        let stale = d.join(format!(".grf.png{TMP_TAG}999999999-0"));
        fs::write(&stale, "partial").unwrap();
        let live = d.join(format!(".grf.png{TMP_TAG}1-0"));
        fs::write(&live, "init's").unwrap();
        write_atomic(&p, b"png").unwrap();
        assert!(!stale.exists());
        assert!(live.exists());
        fs::remove_dir_all(&d).unwrap();
    }

    /// Records are in the partial file as soon as they are appended, and stay there when the
    /// writer is dropped unfinished (an interruption); the destination is untouched until
    /// `finish`, the next run replaces the partial file, and a link at its name is refused.
    #[cfg(unix)]
    #[test]
    fn a_streamed_file_keeps_its_records_until_it_is_finished() {
        let d = scratch("stream");
        let p = d.join("rows.jsonl");
        fs::write(&p, "old\n").unwrap();
        let mut w = StreamFile::create(&p).unwrap();
        assert_eq!(w.partial(), d.join("rows.jsonl.locoproof-partial"));
        w.append(b"{\"a\":1}\n").unwrap();
        w.append(b"{\"b\":2}\n").unwrap();
        let partial = w.partial().to_path_buf();
        assert_eq!(
            fs::read_to_string(&partial).unwrap(),
            "{\"a\":1}\n{\"b\":2}\n"
        );
        drop(w);
        assert_eq!(
            fs::read_to_string(&partial).unwrap(),
            "{\"a\":1}\n{\"b\":2}\n"
        );
        assert_eq!(fs::read_to_string(&p).unwrap(), "old\n");
        let mut w = StreamFile::create(&p).unwrap();
        assert_eq!(fs::read_to_string(&partial).unwrap(), "");
        w.append(b"new\n").unwrap();
        w.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new\n");
        assert!(!partial.exists());
        std::os::unix::fs::symlink(d.join("elsewhere"), &partial).unwrap();
        let e = StreamFile::create(&p)
            .err()
            .expect("a link at the partial name");
        assert!(matches!(e, WriteError::NotRegular { .. }), "{e}");
        assert!(!d.join("elsewhere").exists());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_output_that_is_an_input_is_refused() {
        let d = scratch("input");
        let p = d.join("trial.trc");
        fs::write(&p, "data").unwrap();
        let other = d.join("sub").join("..").join("trial.trc");
        fs::create_dir_all(d.join("sub")).unwrap();
        let e = refuse_inputs([other.as_path()], &[p.as_path()]).unwrap_err();
        assert!(e.to_string().contains("also an input"), "{e}");
        assert!(refuse_inputs([d.join("out.json").as_path()], &[p.as_path()]).is_ok());
        fs::remove_dir_all(&d).unwrap();
    }
}
