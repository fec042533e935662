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
    memchr::memchr_iter(b'\n', bytes).count()
}

/// Powers of ten that an f64 holds exactly.
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A number as `str::parse::<f64>` reads it, with a fast path for the plain decimals that
/// marker files are made of (`-1234.56789`): when the digits form an integer of at most 2^53
/// and there are at most 22 of them after the point, one division by an exact power of ten is
/// the correctly rounded value (Clinger 1990), the same as the standard parser's. Anything else
/// (exponents, `NaN`, `inf`, long mantissas) goes to the standard parser.
pub fn parse_f64(s: &str) -> Option<f64> {
    plain_decimal(s.as_bytes()).or_else(|| s.parse().ok())
}

/// The fast path of [`parse_f64`] alone: the value of a plain decimal (`-1234.56789`, at most
/// 19 digits forming an integer of at most 2^53), `None` for anything else (which
/// [`parse_f64`] hands to the standard parser).
pub fn plain_decimal(b: &[u8]) -> Option<f64> {
    match decimal_at(b, 0) {
        Some((v, end)) if end == b.len() => v,
        _ => None,
    }
}

/// The plain decimal that starts at `b[i]` (sign, digits, optional point and digits) and where
/// it ends: `Some((Some(v), end))` for a number [`plain_decimal`] accepts, `Some((None, i))`
/// when no sign, digit or point starts there, `None` for a malformed or too long one.
fn decimal_at(b: &[u8], mut i: usize) -> Option<(Option<f64>, usize)> {
    let first = i;
    let neg = b.get(i) == Some(&b'-');
    if matches!(b.get(i), Some(b'-' | b'+')) {
        i += 1;
    }
    let mut mantissa: u64 = 0;
    let mut digits = |i: &mut usize| {
        let start = *i;
        while let Some(d) = b.get(*i).map(|c| c.wrapping_sub(b'0')).filter(|&d| d <= 9) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            *i += 1;
        }
        *i - start
    };
    let int_len = digits(&mut i);
    let point = b.get(i) == Some(&b'.');
    let frac_len = if point {
        i += 1;
        digits(&mut i)
    } else {
        0
    };
    if i == first {
        return Some((None, i));
    }
    if int_len == 0 || (point && frac_len == 0) || int_len + frac_len > 19 || mantissa > 1 << 53 {
        return None;
    }
    // At most 19 digits in all, so at most 19 after the point: an exact power of ten.
    let v = mantissa as f64 / EXACT_POW10[frac_len];
    Some((Some(if neg { -v } else { v }), i))
}

/// The field of `row` that starts at `*at` (up to its tab or the row's end; `*at` moves past
/// the tab), read in one pass over its bytes when it is spaces or a plain decimal with spaces
/// around it: `Some(Some(v))`, `v` the value [`plain_decimal`] gives for the decimal, to the bit;
/// `Some(None)` when the field is empty, spaces, or past the row's end; `None` for anything else
/// (which the caller reads by the general path).
pub fn next_plain_field(row: &[u8], at: &mut usize) -> Option<Option<f64>> {
    let n = row.len();
    let mut i = *at;
    if i > n {
        return Some(None);
    }
    while i < n && row[i] == b' ' {
        i += 1;
    }
    let (value, mut i) = decimal_at(row, i)?;
    while i < n && row[i] == b' ' {
        i += 1;
    }
    if i < n && row[i] != b'\t' {
        return None;
    }
    *at = i + 1;
    Some(value)
}

/// The fields of a line between tabs (`a\t\tb` has three), each without the white space
/// around it.
pub fn tab_fields(line: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(line);
    std::iter::from_fn(move || {
        let r = rest?;
        let field = match memchr::memchr(b'\t', r.as_bytes()) {
            Some(i) => {
                rest = Some(&r[i + 1..]);
                &r[..i]
            }
            None => {
                rest = None;
                r
            }
        };
        let t = field.trim_ascii();
        // Other white space (a no-break space) as `str::trim` removes it.
        Some(
            if t.bytes().next().is_some_and(|c| c >= 0x80)
                || t.bytes().last().is_some_and(|c| c >= 0x80)
            {
                t.trim()
            } else {
                t
            },
        )
    })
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

    /// The fast path gives the standard parser's value, bit for bit, and defers to it for
    /// everything it does not handle.
    #[test]
    fn parse_f64_is_the_standard_parser() {
        for s in [
            "0",
            "-0",
            "1",
            "-1234.56789",
            "+3.25",
            "0.1",
            "123456789012345678",
            "9007199254740993",
            "0.30000000000000004",
            "1e5",
            "1E-3",
            "NaN",
            "nan",
            "inf",
            "-inf",
            "Infinity",
            "1.",
            ".5",
            "-.5",
            "",
            "-",
            "1.2.3",
            "12a",
            "1e308",
            "1e309",
            "4.9e-324",
            "0.000000000000000000000001",
            "99999999999999999999",
            "1234.5678901234567890123",
        ] {
            let ours = parse_f64(s);
            let std = s.parse::<f64>().ok();
            assert_eq!(
                ours.map(f64::to_bits),
                std.map(f64::to_bits),
                "{s:?}: {ours:?} vs {std:?}"
            );
        }
        let mut x: u64 = 1;
        for _ in 0..100_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let s = format!("{}.{:05}", (x >> 40) as i64 - (1 << 23), x % 100_000);
            assert_eq!(
                parse_f64(&s).map(f64::to_bits),
                s.parse::<f64>().ok().map(f64::to_bits),
                "{s}"
            );
        }
    }

    #[test]
    fn non_utf8_names_the_line() {
        let mut r = LineReader::new(&b"ok\nbad \xff\n"[..]);
        r.next_line().unwrap();
        assert_eq!(r.next_line().unwrap_err().line, 2);
    }
}
