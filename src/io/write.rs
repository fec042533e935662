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
//! [`refuse_inputs`] checks, before anything is written, that no output of a command is one of
//! its inputs (same canonical path, or the same file by device and inode).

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
    let err = |what: &'static str| {
        let p = path.to_path_buf();
        move |cause| WriteError::Io {
            path: p,
            what,
            cause,
        }
    };
    let result = (|| {
        let file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(err("cannot create a temporary file beside it"))?;
        let mut w = io::BufWriter::with_capacity(1 << 16, EarlyWriteback::new(file));
        fill(&mut w).map_err(err("cannot write"))?;
        let file = w
            .into_inner()
            .map_err(|e| e.into_error())
            .map_err(err("cannot write"))?
            .file;
        if let Ok(meta) = fs::metadata(&dest) {
            file.set_permissions(meta.permissions())
                .map_err(err("cannot keep its permissions"))?;
        }
        file.sync_all().map_err(err("cannot flush to the disk"))?;
        drop(file);
        before_rename(&dest).map_err(err("cannot prepare the replacement"))?;
        fs::rename(&tmp, &dest).map_err(err("cannot replace it"))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    } else if let Ok(d) = fs::File::open(&dir) {
        // Make the rename durable; not every platform can open a directory (best effort).
        let _ = d.sync_all();
    }
    result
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
    inputs: &[&Path],
) -> Result<(), WriteError> {
    for out in outputs {
        for &input in inputs {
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

/// A file that asks the kernel to start writing each 32 MiB back to the disk as soon as it is
/// written (Linux's `sync_file_range`, advisory), so that the fsync that ends a large file (an
/// hour's JSON is hundreds of MB) waits for its last part only, not for all of it.
struct EarlyWriteback {
    file: fs::File,
    /// Where the part not yet handed to the kernel's writeback starts, and its length.
    start: u64,
    pending: u64,
}

impl EarlyWriteback {
    const CHUNK: u64 = 32 << 20;
    fn new(file: fs::File) -> EarlyWriteback {
        EarlyWriteback {
            file,
            start: 0,
            pending: 0,
        }
    }
}

impl Write for EarlyWriteback {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.pending += n as u64;
        if self.pending >= Self::CHUNK {
            start_writeback(&self.file, self.start, self.pending);
            self.start += self.pending;
            self.pending = 0;
        }
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

#[cfg(target_os = "linux")]
fn start_writeback(file: &fs::File, offset: u64, len: u64) {
    use std::os::fd::AsRawFd;
    let (Ok(offset), Ok(len)) = (i64::try_from(offset), i64::try_from(len)) else {
        return;
    };
    // SAFETY: `file` is open for writing and the range lies within what was written to it; the
    // call only schedules writeback (no memory is passed). Its result is advisory: the final
    // fsync still makes the file durable.
    unsafe {
        libc::sync_file_range(file.as_raw_fd(), offset, len, libc::SYNC_FILE_RANGE_WRITE);
    }
}

#[cfg(not(target_os = "linux"))]
fn start_writeback(_: &fs::File, _: u64, _: u64) {}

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
