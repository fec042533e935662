//! Text read from a stream (a file, a pipe, bytes in memory) one line at a time, or in blocks
//! of whole lines, without ever holding more than a line or a block.
//!
//! A UTF-8 byte-order mark at the start is dropped, `\r\n` line ends are accepted, each line is
//! checked to be UTF-8 where it is read, and no line may be longer than [`MAX_LINE_BYTES`]: a
//! stream without line ends (`/dev/zero`, a binary file named `.trc`) is refused at that length
//! instead of growing a buffer until the memory runs out.

use std::io::BufRead;

use crate::io::TextError;

/// Longest line accepted: 64 MiB. The longest real lines are the label lines of files with
/// thousands of columns (a .mot with 100,000 columns has a 1.9 MB label line).
pub const MAX_LINE_BYTES: usize = 64 << 20;

const BOM: &[u8] = b"\xef\xbb\xbf";

/// Lines of a text stream with their 1-based numbers.
pub struct LineReader<R> {
    inner: R,
    /// Number of the last line returned (0 before the first).
    line: usize,
    /// Bytes consumed from the stream.
    bytes: u64,
    buf: Vec<u8>,
}

/// The number of line ends in `bytes`.
pub fn count_lines(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

/// `bytes` as UTF-8, or an error naming the line (`first_line` is the number of its first line).
pub fn utf8(bytes: &[u8], first_line: usize) -> Result<&str, TextError> {
    std::str::from_utf8(bytes).map_err(|e| TextError {
        line: first_line + count_lines(&bytes[..e.valid_up_to()]),
        why: "not UTF-8 text".into(),
    })
}

impl<R: BufRead> LineReader<R> {
    pub fn new(inner: R) -> Self {
        LineReader {
            inner,
            line: 0,
            bytes: 0,
            buf: Vec::new(),
        }
    }

    /// Number of the last line returned (or of the last line of the last block).
    pub fn line(&self) -> usize {
        self.line
    }

    /// Bytes read from the stream so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    fn io_error(&self, e: &std::io::Error) -> TextError {
        TextError {
            line: self.line + 1,
            why: format!("cannot read: {e}"),
        }
    }

    /// Appends the rest of the current line (its `\n` included) to `out`. False at the end of
    /// the stream with nothing read.
    fn read_raw_line(&mut self, out: &mut Vec<u8>) -> Result<bool, TextError> {
        let start = out.len();
        loop {
            let avail = match self.inner.fill_buf() {
                Ok(a) => a,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.io_error(&e)),
            };
            if avail.is_empty() {
                return Ok(out.len() > start);
            }
            let (take, done) = match avail.iter().position(|&b| b == b'\n') {
                Some(i) => (i + 1, true),
                None => (avail.len(), false),
            };
            out.extend_from_slice(&avail[..take]);
            self.inner.consume(take);
            self.bytes += take as u64;
            if out.len() - start > MAX_LINE_BYTES {
                return Err(TextError {
                    line: self.line + 1,
                    why: format!(
                        "line longer than {} MiB: not a text file of this format",
                        MAX_LINE_BYTES >> 20
                    ),
                });
            }
            if done {
                return Ok(true);
            }
        }
    }

    /// The next line without its line end, with its number, or `None` at the end of the text.
    pub fn next_line(&mut self) -> Result<Option<(usize, &str)>, TextError> {
        self.buf.clear();
        let mut raw = std::mem::take(&mut self.buf);
        let got = self.read_raw_line(&mut raw);
        self.buf = raw;
        if !got? {
            return Ok(None);
        }
        self.line += 1;
        let mut l = self.buf.as_slice();
        if self.line == 1 {
            l = l.strip_prefix(BOM).unwrap_or(l);
        }
        let l = l.strip_suffix(b"\n").unwrap_or(l);
        let l = l.strip_suffix(b"\r").unwrap_or(l);
        utf8(l, self.line).map(|t| Some((self.line, t)))
    }

    /// Appends whole lines (about `target` bytes, at least one line unless the text has ended)
    /// to `out`, and returns the number of the first of them, or `None` at the end of the text.
    /// The lines keep their line ends and are not checked for UTF-8.
    pub fn next_block(
        &mut self,
        target: usize,
        out: &mut Vec<u8>,
    ) -> Result<Option<usize>, TextError> {
        let start = out.len();
        let first = self.line + 1;
        while out.len() - start < target {
            let avail = match self.inner.fill_buf() {
                Ok(a) => a,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.io_error(&e)),
            };
            if avail.is_empty() {
                break;
            }
            let take = avail.len().min(target - (out.len() - start));
            out.extend_from_slice(&avail[..take]);
            self.inner.consume(take);
            self.bytes += take as u64;
        }
        if out.len() == start {
            return Ok(None);
        }
        if out.last() != Some(&b'\n') {
            // Finish the line the block ends in (bounded like any line).
            self.read_raw_line(out)?;
        }
        self.line += count_lines(&out[start..]);
        if out.last() != Some(&b'\n') {
            self.line += 1; // a last line without a line end
        }
        Ok(Some(first))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bom_crlf_and_numbers() {
        let mut r = LineReader::new(&b"\xef\xbb\xbfPathFileType\r\nb\n\nlast"[..]);
        assert_eq!(r.next_line().unwrap(), Some((1, "PathFileType")));
        assert_eq!(r.next_line().unwrap(), Some((2, "b")));
        assert_eq!(r.next_line().unwrap(), Some((3, "")));
        assert_eq!(r.next_line().unwrap(), Some((4, "last")));
        assert_eq!(r.line(), 4);
        assert_eq!(r.next_line().unwrap(), None);
    }

    #[test]
    fn blocks_end_at_line_ends_and_count_lines() {
        let text = b"h\n1 2\n3 4\n5 6\n7";
        let mut r = LineReader::new(&text[..]);
        r.next_line().unwrap();
        let mut out = Vec::new();
        assert_eq!(r.next_block(3, &mut out).unwrap(), Some(2));
        assert_eq!(out, b"1 2\n");
        assert_eq!(r.line(), 2);
        out.clear();
        assert_eq!(r.next_block(100, &mut out).unwrap(), Some(3));
        assert_eq!(out, b"3 4\n5 6\n7");
        assert_eq!(r.line(), 5);
        out.clear();
        assert_eq!(r.next_block(100, &mut out).unwrap(), None);
    }

    #[test]
    fn a_stream_without_line_ends_is_refused_at_the_limit() {
        use std::io::Read;
        let zeros = std::io::repeat(0).take(MAX_LINE_BYTES as u64 + 10);
        let zeros = std::io::BufReader::new(zeros);
        let e = LineReader::new(zeros).next_line().unwrap_err();
        assert!(e.why.contains("line longer than"), "{e}");
    }

    #[test]
    fn non_utf8_names_the_line() {
        let mut r = LineReader::new(&b"ok\nbad \xff\n"[..]);
        r.next_line().unwrap();
        assert_eq!(r.next_line().unwrap_err().line, 2);
    }
}
