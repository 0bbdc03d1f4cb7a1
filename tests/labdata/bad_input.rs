//! Bad input: an error naming file, line (and column), or a warning; never a panic.

use super::{error, import};
use triax::labdata::{ColumnRef, ImportOptions};
use triax::record::Channel;

fn none() -> ImportOptions {
    ImportOptions::default()
}

#[test]
fn empty_and_blank_files_are_errors_at_line_1() {
    for text in ["", "\n\n  \r\n"] {
        let e = error(text.as_bytes(), &none());
        assert!(e.starts_with("t.csv:1:") && e.contains("empty"), "{e}");
    }
}

#[test]
fn missing_channels_are_named_with_the_columns_found() {
    let e = error(b"Time (s),Temperature (s)\n0,1\n1,2\n", &none());
    assert!(e.starts_with("t.csv:1:"), "{e}");
    assert!(
        e.contains("deviator stress") && e.contains("axial strain"),
        "{e}"
    );
    assert!(e.contains("Time (s), Temperature (s)"), "{e}");
    // Force without a diameter: the message says what would help.
    let e = error(b"Load (lbf),Ex (E)\n0,0\n1,0.1\n", &none());
    assert!(
        e.contains("--diameter") && !e.contains("axial strain"),
        "{e}"
    );
}

#[test]
fn unknown_unit_names_column_and_unit() {
    let e = error(b"q (furlong),Ex (E)\n0,0\n1,1\n", &none());
    assert!(
        e.starts_with("t.csv:1:1:") && e.contains("`q (furlong)`") && e.contains("furlong"),
        "{e}"
    );
    let e = error(b"q (kPa),Ex (mm)\n0,0\n1,1\n", &none());
    assert!(e.starts_with("t.csv:1:2:") && e.contains("length"), "{e}");
}

#[test]
fn nan_text_and_blank_cells_drop_rows_with_a_warning_naming_lines() {
    let r = import("q (kPa),Ex (E),Note\n0,0,a\nNaN,0.1,b\n2,,c\n3,0.3,\ninf,0.4,d\n");
    assert_eq!(r.channel(Channel::DeviatorStress).unwrap(), &[0.0, 3000.0]);
    let w = r
        .warnings
        .iter()
        .find(|w| w.contains("dropped"))
        .expect("a drop warning");
    assert!(
        w.contains("dropped 3 rows") && w.contains("lines 3, 4, 6"),
        "{w}"
    );
}

#[test]
fn garbage_cell_names_file_line_and_column() {
    let e = error(
        b"q (kPa),Ex (E)\n0,0\n1,0.1\n2,abc\n3,0.3\n4,0.4\n",
        &none(),
    );
    assert!(
        e.starts_with("t.csv:4:2:") && e.contains("`abc`") && e.contains("Ex (E)"),
        "{e}"
    );
}

#[test]
fn too_many_fields_names_the_line() {
    let e = error(b"q (kPa),Ex (E)\n0,0\n1,0.1\n2,0.2,9,9\n3,0.3\n", &none());
    assert!(e.starts_with("t.csv:4:"), "{e}");
}

#[test]
fn a_bad_row_past_the_first_parser_chunk_is_named_at_its_line() {
    // Rows are parsed 65536 at a time: a long row and a text cell in the second chunk are
    // found at their own lines, and the rows of every chunk arrive in order.
    let table = |bad_row: usize, bad: &str| {
        let mut text = String::from("q (kPa),Ex (E)\n");
        for i in 0..70_000 {
            if i == bad_row {
                text.push_str(bad);
            } else {
                text.push_str(&format!("{i},{}\n", i as f64 * 1e-6));
            }
        }
        text
    };
    let e = error(table(69_000, "7,0.1,9\n").as_bytes(), &none());
    assert!(
        e.starts_with("t.csv:69002:") && e.contains("3 fields"),
        "{e}"
    );
    let e = error(table(68_000, "7,abc\n").as_bytes(), &none());
    assert!(
        e.starts_with("t.csv:68002:2:") && e.contains("`abc`"),
        "{e}"
    );
    let r = import(&table(usize::MAX, ""));
    let q = r.channel(Channel::DeviatorStress).unwrap();
    assert_eq!(q.len(), 70_000);
    assert!(q.iter().enumerate().all(|(i, v)| *v == i as f64 * 1e3));
}

#[test]
fn a_quote_left_open_is_named_at_its_line_and_field() {
    // Found by the fuzzer: the open quote made the parser read the next lines into one cell,
    // so it returned fewer rows than it was given, and the importer indexed past them.
    let e = error(
        b"q (kPa)\tEx (E)\n0\t0\n1\t\"0.1\n2\t0.2\n3\t0.3\n",
        &none(),
    );
    assert!(
        e.starts_with("t.csv:3:2:") && e.contains("does not close on its line"),
        "{e}"
    );
}

#[test]
fn constant_column_and_duplicated_rows_warn_and_keep() {
    let r = import("Time (s),q (kPa),Ex (E),Ey (E)\n0,0,0,0\n1,1,0.1,0\n1,1,0.1,0\n2,2,0.2,0\n");
    assert_eq!(r.len(), 4);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("`Ey (E)`") && w.contains("constant")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("1 duplicated rows") && w.contains("line 4")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn unmapped_columns_are_reported_not_silently_dropped() {
    let r = import("q (kPa),Ex (E),Temperature (C)\n0,0,20\n1,0.1,21\n");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("not imported") && w.contains("Temperature")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn map_to_a_missing_column_names_the_parameter() {
    let opts = ImportOptions {
        map: vec![(ColumnRef::Index(7), Channel::Time)],
        ..none()
    };
    let e = error(b"q (kPa),Ex (E)\n0,0\n1,1\n", &opts);
    assert!(
        e.starts_with("t.csv:1:")
            && e.contains("--map")
            && e.contains("#7")
            && e.contains("q (kPa)"),
        "{e}"
    );
}

#[test]
fn text_without_numbers_is_an_error_at_a_line() {
    let e = error(b"just some words\nand more words\n", &none());
    assert!(e.starts_with("t.csv:1:") && e.contains("no table"), "{e}");
}

#[test]
fn binary_files_are_refused_before_they_are_read() {
    // A file of NUL bytes (a disk image, say) is refused from its first block, whatever its
    // size; in memory as well as from disk.
    let e = error(&[0u8; 4096], &none());
    assert!(
        e.starts_with("t.csv:") && e.contains("binary content"),
        "{e}"
    );
    let path = std::env::temp_dir().join(format!("triax_nul_{}.csv", std::process::id()));
    std::fs::write(&path, vec![0u8; 1 << 20]).unwrap();
    let e = triax::labdata::import_file(&path, &none())
        .err()
        .unwrap()
        .to_string();
    std::fs::remove_file(&path).unwrap();
    assert!(e.contains("binary content") && e.contains("byte 0"), "{e}");
}
