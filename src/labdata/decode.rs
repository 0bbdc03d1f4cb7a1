//! Bytes to text: UTF-16 with a byte-order mark, UTF-8 with or without one, Latin-1
//! (ISO-8859-1) fallback; binary content refused.

use crate::error::{Error, Result};
use crate::memory::gib;
use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

/// The text of a file and how it was decoded.
pub(crate) struct Decoded<'a> {
    /// The file's text (BOM removed): the bytes themselves when they are UTF-8.
    pub text: Cow<'a, str>,
    /// `Some(note)` when the bytes were not plain UTF-8 (BOM stripped, Latin-1 used).
    pub note: Option<String>,
}

/// How much of a file's start is inspected for binary content, B.
const HEAD: usize = 8192;

/// Peak memory of an import per byte of file: a bound with margin on the measured 3.2 and 2.8
/// (`triax analyze` of a 100 MB and a 3.1 GB record, peak resident set), where the text, its
/// line index, the parsed columns and the row bookkeeping are held at once.
pub(crate) const MEMORY_PER_FILE_BYTE: f64 = 4.0;

/// Reads a file whose content must be text: its first [`HEAD`] bytes are checked before the
/// rest is read, so a binary file is refused without being loaded, and a file whose import
/// needs more memory than the machine has is refused before it is read.
pub(crate) fn read_text_file(path: &Path) -> Result<Vec<u8>> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    check_memory(path, size, crate::memory::available_bytes())?;
    let mut bytes = Vec::new();
    (&mut file)
        .take(HEAD as u64)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    check_text(path, &bytes)?;
    file.read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}

/// Refuses a file of `size` bytes whose import would need more than `available` bytes of
/// memory.
fn check_memory(path: &Path, size: u64, available: Option<f64>) -> Result<()> {
    let need = MEMORY_PER_FILE_BYTE * size as f64;
    match available {
        Some(available) if need > available => Err(Error::parse(
            path,
            None,
            None,
            format!(
                "the file is {}; importing it needs about {} of memory ({MEMORY_PER_FILE_BYTE} bytes per byte of text) and this machine has {} available: split the record or decimate it",
                gib(size as f64),
                gib(need),
                gib(available)
            ),
        )),
        _ => Ok(()),
    }
}

/// Refuses content whose start holds a NUL byte outside UTF-16 text (a binary file, not an
/// export of a table), naming its line, column and byte offset.
fn check_text(path: &Path, bytes: &[u8]) -> Result<()> {
    if utf16_order(bytes).is_some() {
        return Ok(());
    }
    let head = &bytes[..bytes.len().min(HEAD)];
    match head.iter().position(|&b| b == 0) {
        Some(offset) => Err(Error::not_a_table(
            path,
            Some(1 + head[..offset].iter().filter(|&&b| b == b'\n').count()),
            Some(
                offset
                    - head[..offset]
                        .iter()
                        .rposition(|&b| b == b'\n')
                        .map_or(0, |k| k + 1)
                    + 1,
            ),
            format!(
                "binary content (a NUL byte at byte {offset}): not a text table; export the test as CSV or TSV"
            ),
        )),
        None => Ok(()),
    }
}

/// The byte order of UTF-16 text with a byte-order mark: `Some(true)` little-endian.
fn utf16_order(bytes: &[u8]) -> Option<bool> {
    match bytes {
        [0xFF, 0xFE, ..] => Some(true),
        [0xFE, 0xFF, ..] => Some(false),
        _ => None,
    }
}

/// Decodes bytes as UTF-16 with a byte-order mark, as UTF-8 (stripping a BOM) or, when they
/// are not valid UTF-8, as Latin-1, where every byte is the code point of the same value (so
/// `mm\xB3` becomes `mm³`). Binary content is refused (see [`read_text_file`]).
pub(crate) fn decode<'a>(path: &Path, bytes: &'a [u8]) -> Result<Decoded<'a>> {
    check_text(path, bytes)?;
    if let Some(little) = utf16_order(bytes) {
        let units = bytes[2..].chunks_exact(2).map(|p| {
            let pair = [p[0], p[1]];
            if little {
                u16::from_le_bytes(pair)
            } else {
                u16::from_be_bytes(pair)
            }
        });
        let text: String = char::decode_utf16(units)
            .map(|c| c.unwrap_or(char::REPLACEMENT_CHARACTER))
            .collect();
        let order = if little { "little" } else { "big" };
        return Ok(Decoded {
            text: Cow::Owned(text),
            note: Some(format!(
                "decoded as UTF-16 ({order}-endian, byte-order mark removed)"
            )),
        });
    }
    let (body, bom) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => (rest, true),
        None => (bytes, false),
    };
    Ok(match std::str::from_utf8(body) {
        Ok(text) => Decoded {
            text: Cow::Borrowed(text),
            note: bom.then(|| "UTF-8 byte-order mark removed".to_string()),
        },
        Err(_) => Decoded {
            text: Cow::Owned(body.iter().map(|&b| b as char).collect()),
            note: Some("file is not valid UTF-8; decoded as Latin-1 (ISO-8859-1)".to_string()),
        },
    })
}

/// Splits text into lines, accepting LF, CRLF and lone CR line endings.
pub(crate) fn lines(text: &str) -> Vec<&str> {
    let mut out: Vec<&str> = text
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .collect();
    if out.last() == Some(&"") {
        out.pop();
    }
    if out.len() == 1 && out[0].contains('\r') {
        return out[0].split('\r').collect();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bom_is_stripped_and_noted() {
        let d = decode(Path::new("a.csv"), b"\xEF\xBB\xBFTime,Load\n").unwrap();
        assert_eq!(d.text, "Time,Load\n");
        assert!(d.note.unwrap().contains("byte-order mark"));
    }

    #[test]
    fn latin1_superscript_three_decodes() {
        let d = decode(Path::new("a.csv"), b"Volume (mm\xB3)").unwrap();
        assert_eq!(d.text, "Volume (mm³)");
        assert!(d.note.unwrap().contains("Latin-1"));
    }

    #[test]
    fn utf16_decodes_and_binary_is_refused_at_its_first_nul() {
        let mut le = vec![0xFF, 0xFE];
        le.extend("Time,Load\n".encode_utf16().flat_map(u16::to_le_bytes));
        let d = decode(Path::new("a.csv"), &le).unwrap();
        assert_eq!(d.text, "Time,Load\n");
        assert!(d.note.unwrap().contains("little-endian"));
        let mut be = vec![0xFE, 0xFF];
        be.extend("kN".encode_utf16().flat_map(u16::to_be_bytes));
        assert_eq!(decode(Path::new("a.csv"), &be).unwrap().text, "kN");
        let e = decode(Path::new("x.bin"), b"Time\0\0")
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("x.bin:1:5:") && e.contains("byte 4"), "{e}");
    }

    #[test]
    fn a_file_too_large_for_the_memory_is_refused_with_the_estimate() {
        let path = Path::new("huge.csv");
        let gib = 1024.0 * 1024.0 * 1024.0;
        let e = check_memory(path, 3 << 30, Some(8.0 * gib))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("huge.csv")
                && e.contains("3.000 GiB")
                && e.contains("12.000 GiB")
                && e.contains("8.000 GiB available"),
            "{e}"
        );
        check_memory(path, 1 << 30, Some(8.0 * gib)).unwrap();
        check_memory(path, 3 << 30, None).unwrap();
    }

    #[test]
    fn crlf_lf_and_cr_lines() {
        assert_eq!(lines("a\r\nb\r\n"), vec!["a", "b"]);
        assert_eq!(lines("a\nb"), vec!["a", "b"]);
        assert_eq!(lines("a\rb\r"), vec!["a", "b"]);
    }
}
