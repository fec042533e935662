//! What the commands print: to stdout, ending quietly when the reader goes away (`… | head`).

use std::io::{self, Write};

use anyhow::Result;
use serde::Serialize;

/// A closed pipe: the command stops, and `main` exits without an error message.
#[derive(Debug, thiserror::Error)]
#[error("stdout was closed")]
pub struct BrokenPipe;

fn map(e: io::Error) -> anyhow::Error {
    if e.kind() == io::ErrorKind::BrokenPipe {
        BrokenPipe.into()
    } else {
        anyhow::Error::new(e).context("cannot write to stdout")
    }
}

/// Prints `text` as it is.
pub fn print(text: &str) -> Result<()> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes()).map_err(map)?;
    out.flush().map_err(map)
}

/// Prints a JSON document (pretty), streamed to stdout.
pub fn print_json(doc: &impl Serialize) -> Result<()> {
    let mut out = io::BufWriter::new(io::stdout().lock());
    serde_json::to_writer_pretty(&mut out, doc).map_err(|e| match e.io_error_kind() {
        Some(kind) => map(kind.into()),
        None => anyhow::Error::new(e),
    })?;
    out.write_all(b"\n").map_err(map)?;
    out.flush().map_err(map)
}

/// Writes a line to stderr; a closed stderr (`2>&1 | head`) is not an error and never a panic,
/// as `eprintln!` would make it.
pub fn note(text: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(err, "{text}");
}

/// Whether an error is a closed stdout (to be ended quietly).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<BrokenPipe>().is_some()
            || c.downcast_ref::<io::Error>()
                .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}
