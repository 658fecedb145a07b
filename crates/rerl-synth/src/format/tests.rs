//! The example-file formats on good and bad input (each error names its line).

use super::*;

fn ab() -> Alphabet {
    Alphabet::new("01").unwrap()
}

#[test]
fn lines_format() {
    let text = "# header | with | pipes\n+ 0\n\n+\n-   1 # trailing comment\n- 01\r\n+ 0\n";
    let e = parse_examples(text, Some(Format::Lines), None).unwrap();
    assert_eq!(e.positive(), ["0", ""]);
    assert_eq!(e.negative(), ["1", "01"]);
    assert_eq!(e.alphabet().to_string(), "01");
}

#[test]
fn lines_format_lone_sign_with_comment_is_empty_string() {
    let e = parse_examples("+ # the empty string\n- 0\n", None, None).unwrap();
    assert_eq!(e.positive(), [""]);
}

#[test]
fn sections_format() {
    let text = "w has + and - in its\ndescription\n++\n0\n\"01\"\n\n\"\"\n--\n1\n  10  \n";
    assert_eq!(Format::detect(text), Some(Format::Sections));
    let e = parse_examples(text, None, None).unwrap();
    assert_eq!(e.positive(), ["0", "01", ""]);
    assert_eq!(e.negative(), ["1", "10"]);
}

#[test]
fn sections_format_without_negatives() {
    let e = parse_examples("++\n0\n--\n", None, None).unwrap();
    assert_eq!(e.positive(), ["0"]);
    assert!(e.negative().is_empty());
}

#[test]
fn json_lines_format() {
    let text = "{\"trajectory\": \"WISG\", \"label\": true}\n\n{\"label\": false, \"trajectory\": \"\", \"env\": 3}\n";
    assert_eq!(Format::detect(text), Some(Format::JsonLines));
    let e = parse_examples(text, None, None).unwrap();
    assert_eq!(e.positive(), ["WISG"]);
    assert_eq!(e.negative(), [""]);
    assert_eq!(e.alphabet().to_string(), "GISW");
}

#[test]
fn given_alphabet_is_kept() {
    let a = Alphabet::new("WISG").unwrap();
    let e = parse_examples("+ WI\n- G\n", None, Some(&a)).unwrap();
    assert_eq!(e.alphabet(), &a);
}

#[test]
fn format_names_round_trip() {
    for f in Format::ALL {
        assert_eq!(f.name().parse::<Format>().unwrap(), f);
    }
    assert!(matches!(
        "csv".parse::<Format>(),
        Err(FormatError::UnknownFormatName { name }) if name == "csv"
    ));
}

#[test]
fn empty_input_is_no_examples() {
    for text in ["", "\n\n", "# only a comment\n"] {
        assert_eq!(
            parse_examples(text, None, None),
            Err(FormatError::NoExamples),
            "{text:?}"
        );
    }
    assert_eq!(
        parse_examples("", Some(Format::JsonLines), None),
        Err(FormatError::NoExamples)
    );
    assert_eq!(
        parse_examples("text\n++\n--\n", None, None),
        Err(FormatError::NoExamples)
    );
}

#[test]
fn undetected_format_names_the_line() {
    let e = parse_examples("# c\n\nhello world\n", None, None).unwrap_err();
    assert_eq!(
        e,
        FormatError::Undetected {
            line: 3,
            content: "hello world".into()
        }
    );
}

#[test]
fn malformed_lines_name_line_and_content() {
    let cases = [
        ("+ 0\n* 01\n", 2, "* 01"),
        ("+ 0\n- 0 1\n", 2, "- 0 1"),
        ("+ 0\n++ 1\n", 2, "++ 1"),
        ("+ 0\n01\n", 2, "01"),
    ];
    for (text, line, content) in cases {
        match parse_examples(text, Some(Format::Lines), None) {
            Err(FormatError::Malformed {
                line: l, content: c, ..
            }) => {
                assert_eq!((l, c.as_str()), (line, content), "{text:?}")
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn malformed_sections() {
    let e = parse_examples("++\n0 1\n--\n", None, None).unwrap_err();
    assert!(matches!(e, FormatError::Malformed { line: 2, .. }), "{e:?}");
    let e = parse_examples("++\n0\n--\n1\n--\n", None, None).unwrap_err();
    assert!(matches!(e, FormatError::Malformed { line: 5, .. }), "{e:?}");
    let e = parse_examples("++\n0\n++\n", None, None).unwrap_err();
    assert!(matches!(e, FormatError::Malformed { line: 3, .. }), "{e:?}");
    let e = parse_examples("text\n++\n0\n", None, None).unwrap_err();
    assert!(
        matches!(e, FormatError::MissingMarker { marker: "--", .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = parse_examples("0\n--\n1\n", Some(Format::Sections), None).unwrap_err();
    assert!(
        matches!(e, FormatError::MissingMarker { marker: "++", .. }),
        "{e:?}"
    );
}

#[test]
fn malformed_json_lines() {
    let text = "{\"trajectory\": \"01\", \"label\": true}\n{\"trajectory\": \"0\"}\n";
    let e = parse_examples(text, None, None).unwrap_err();
    assert!(matches!(&e, FormatError::Malformed { line: 2, .. }), "{e:?}");
    assert!(e.to_string().contains("label"), "{e}");
    let e = parse_examples("{\"trajectory\": 1, \"label\": true}\n", None, None).unwrap_err();
    assert!(matches!(e, FormatError::Malformed { line: 1, .. }), "{e:?}");
    let e = parse_examples("{not json\n", None, None).unwrap_err();
    assert!(matches!(e, FormatError::Malformed { line: 1, .. }), "{e:?}");
}

#[test]
fn unknown_symbol_names_line_and_symbol() {
    let e = parse_examples("+ 01\n- 0\n+ 012\n", None, Some(&ab())).unwrap_err();
    assert_eq!(
        e,
        FormatError::UnknownSymbol {
            line: 3,
            symbol: '2',
            string: "012".into(),
            alphabet: "01".into()
        }
    );
    assert!(e.to_string().contains("line 3"), "{e}");
}

#[test]
fn operator_character_names_line() {
    let e = parse_examples("++\n0\n--\n0*\n", None, None).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::BadSymbol {
                line: 4,
                symbol: '*',
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn contradiction_names_string_and_both_lines() {
    let e = parse_examples("+ 0\n+ 01\n- 1\n- 01\n", None, None).unwrap_err();
    assert_eq!(
        e,
        FormatError::Contradiction {
            string: "01".into(),
            positive_line: 2,
            negative_line: 4
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("\"01\"") && msg.contains("line 2") && msg.contains("line 4"),
        "{msg}"
    );
    // The empty string, negative before positive.
    let e = parse_examples("-\n+ 0\n+\n", None, None).unwrap_err();
    assert_eq!(
        e,
        FormatError::Contradiction {
            string: String::new(),
            positive_line: 3,
            negative_line: 1
        }
    );
}

#[test]
fn first_contradiction_in_reading_order_is_reported() {
    let e = parse_examples("+ 1\n+ 0\n- 0\n- 1\n", None, None).unwrap_err();
    assert!(
        matches!(e, FormatError::Contradiction { ref string, .. } if string == "0"),
        "{e:?}"
    );
}

/// Counts `a/b` right after `marker` in `header`.
fn counts_after(header: &str, marker: &str) -> (usize, usize) {
    let rest = &header[header
        .find(marker)
        .unwrap_or_else(|| panic!("{marker:?} in {header:?}"))
        + marker.len()..];
    let word = rest.split_whitespace().next().expect("counts");
    let (p, n) = word.split_once('/').expect("p/n");
    (p.parse().expect("p"), n.parse().expect("n"))
}

/// The `.txt` files of `dir`.
/// `counts`, read from `path`, are those the `header` states after `marker`.
fn assert_counts_after(path: &std::path::Path, counts: (usize, usize), header: &str, marker: &str) {
    assert_eq!(counts, counts_after(header, marker), "{}", path.display());
}

fn txt_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let paths = entries.map(|e| e.expect("directory entry").path());
    paths
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .collect()
}

/// The file's first line and the (positive, negative) counts it parses to.
fn header_and_counts(path: &std::path::Path) -> (String, (usize, usize)) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let e = parse_examples(&text, None, None).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = text.lines().next().unwrap_or_default().to_string();
    (header, (e.positive().len(), e.negative().len()))
}

/// Every file of the benchmark folders parses, with the counts its header states.
#[test]
fn reads_every_benchmark_file() {
    let Some(root) = std::env::var_os("RERL_BENCHMARKS") else {
        // Past the harness's capture, so that the skip shows (see tests/common `skipped`).
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "skipped: RERL_BENCHMARKS unset: benchmark files not read"
        );
        return;
    };
    let root = std::path::PathBuf::from(root);
    let mut read = 0;
    for path in txt_files(&root.join("alpharegex")) {
        let (header, counts) = header_and_counts(&path);
        assert_counts_after(&path, counts, &header, "-> expanded unique ");
        // The raw file of the same problem, in the section format (its wildcard X read as a symbol).
        let raw = root.join("alpharegex/raw").join(path.file_stem().expect("stem"));
        let text = std::fs::read_to_string(&raw).expect("raw file");
        assert_eq!(Format::detect(&text), Some(Format::Sections), "{}", raw.display());
        let (_, raw_counts) = header_and_counts(&raw);
        assert_counts_after(&raw, raw_counts, &header, "raw pos/neg ");
        read += 2;
    }
    for kind in ["type1", "type2"] {
        for path in txt_files(&root.join("paresy").join(kind)) {
            let (header, counts) = header_and_counts(&path);
            let stated = |key: &str| -> usize {
                let value = header.split(key).nth(1).and_then(|r| r.split_whitespace().next());
                value
                    .and_then(|v| v.parse().ok())
                    .unwrap_or_else(|| panic!("{key} in {header:?}"))
            };
            assert_eq!(counts, (stated("|P|="), stated("|N|=")), "{}", path.display());
            read += 1;
        }
    }
    assert!(read >= 50 + 430, "read only {read} files");
}
