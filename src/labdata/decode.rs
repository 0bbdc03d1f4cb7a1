//! Bytes to text: UTF-8 with or without a byte-order mark, Latin-1 (ISO-8859-1) fallback.

/// The text of a file and how it was decoded.
pub(crate) struct Decoded {
    /// The file's text (BOM removed).
    pub text: String,
    /// `Some(note)` when the bytes were not plain UTF-8 (BOM stripped, Latin-1 used).
    pub note: Option<String>,
}

/// Decodes bytes as UTF-8 (stripping a BOM) or, when they are not valid UTF-8, as Latin-1,
/// where every byte is the code point of the same value (so `mm\xB3` becomes `mm³`).
pub(crate) fn decode(bytes: &[u8]) -> Decoded {
    let (body, bom) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => (rest, true),
        None => (bytes, false),
    };
    match std::str::from_utf8(body) {
        Ok(text) => Decoded {
            text: text.to_string(),
            note: bom.then(|| "UTF-8 byte-order mark removed".to_string()),
        },
        Err(_) => Decoded {
            text: body.iter().map(|&b| b as char).collect(),
            note: Some("file is not valid UTF-8; decoded as Latin-1 (ISO-8859-1)".to_string()),
        },
    }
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
        let d = decode(b"\xEF\xBB\xBFTime,Load\n");
        assert_eq!(d.text, "Time,Load\n");
        assert!(d.note.unwrap().contains("byte-order mark"));
    }

    #[test]
    fn latin1_superscript_three_decodes() {
        let d = decode(b"Volume (mm\xB3)");
        assert_eq!(d.text, "Volume (mm³)");
        assert!(d.note.unwrap().contains("Latin-1"));
    }

    #[test]
    fn crlf_lf_and_cr_lines() {
        assert_eq!(lines("a\r\nb\r\n"), vec!["a", "b"]);
        assert_eq!(lines("a\nb"), vec!["a", "b"]);
        assert_eq!(lines("a\rb\r"), vec!["a", "b"]);
    }
}
