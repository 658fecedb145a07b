//! The report's prose against its tables: every number a written conclusion of
//! `experiments/sensitivity.toml` quotes must stand in a table of its claim's section (or of the
//! runs section), so that a conclusion cannot drift from the records it was written from. The
//! sentences the report writes itself are generated from the counts.

/// The numbers of `text` outside code spans (regexes): runs of digits with their decimals and
/// thousands commas (`1,265` reads 1265), signs dropped. Digits that are part of a word (`c2`,
/// `2N`, `rerl-k3`, `1x`) name something and are not read.
pub fn numbers(text: &str) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut code) = (0, false);
    let digit = |k: usize| chars.get(k).is_some_and(char::is_ascii_digit);
    while i < chars.len() {
        let c = chars[i];
        if c == '`' {
            code = !code;
            i += 1;
            continue;
        }
        if code || !c.is_ascii_digit() {
            i += 1;
            continue;
        }
        let in_word = i > 0 && chars[i - 1].is_alphabetic();
        let mut number = String::new();
        while i < chars.len() {
            if digit(i) {
                number.push(chars[i]);
                i += 1;
            } else if chars[i] == ',' && (1..=3).all(|d| digit(i + d)) && !digit(i + 4) {
                i += 1;
            } else if chars[i] == '.' && digit(i + 1) && !number.contains('.') {
                number.push('.');
                i += 1;
            } else {
                break;
            }
        }
        if !in_word && !chars.get(i).is_some_and(|c| c.is_alphabetic()) {
            out.push(number);
        }
    }
    out
}

/// The numbers of `prose` that no table line (a line starting with `|`) of `sections` holds.
pub fn unbacked(prose: &str, sections: &[&str]) -> Vec<String> {
    let mut held: Vec<String> = Vec::new();
    for s in sections {
        for line in s.lines().filter(|l| l.trim_start().starts_with('|')) {
            held.extend(numbers(&line.replace('`', "")));
        }
    }
    let mut out: Vec<String> = numbers(prose).into_iter().filter(|n| !held.contains(n)).collect();
    out.dedup();
    out
}

/// The section of `report` headed `## {title}`, to the next heading of its level.
pub fn section<'a>(report: &'a str, title: &str) -> Option<&'a str> {
    let start = report.find(&format!("\n## {title}\n"))? + 1;
    let rest = &report[start..];
    let end = rest[3..].find("\n## ").map_or(rest.len(), |e| e + 3);
    Some(&rest[..end])
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::variants::VariantList;

    #[test]
    fn numbers_are_read_outside_code() {
        assert_eq!(
            numbers("RERL (0.645) is best in 6 of 15 pairs of c2, 1,265 each; `(0|1)*` at 2N = 14."),
            ["0.645", "6", "15", "1265", "14"]
        );
        assert_eq!(numbers("+0.35, and -0.2 with 1x data."), ["0.35", "0.2"]);
    }

    #[test]
    fn a_number_no_table_holds_is_caught() {
        let tables = "| paper | 0.645 ± 0.035 (n 480) | 6 / 0 / 9 |\nRERL is 0.933 in prose.\n";
        assert_eq!(
            unbacked("RERL (0.645) wins 6 of 9.", &[tables]),
            Vec::<String>::new()
        );
        assert_eq!(unbacked("f1 at 2N = 14 is 0.933.", &[tables]), ["14", "0.933"]);
        assert_eq!(unbacked("`0.933` is a regex", &[tables]), Vec::<String>::new());
        let report = "# T\n\n## a\n\n| 1 |\n\n## b\n\n| 2 |\n";
        assert_eq!(section(report, "a"), Some("## a\n\n| 1 |\n"));
        assert_eq!(section(report, "b"), Some("## b\n\n| 2 |\n"));
    }

    /// The committed report against the committed conclusions (regenerate the report with
    /// `cargo xtask plot sensitivity` after editing either).
    #[test]
    fn every_number_of_a_conclusion_is_in_its_tables() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let list = VariantList::read(&root.join("experiments/sensitivity.toml")).unwrap();
        let report = std::fs::read_to_string(root.join("docs/SENSITIVITY.md")).unwrap();
        let runs = section(&report, "Runs").expect("a runs section");
        for c in &list.conclusions {
            let own = section(&report, &c.claim).unwrap_or_else(|| panic!("no section {}", c.claim));
            let missing = unbacked(&c.text, &[own, runs]);
            assert!(
                missing.is_empty(),
                "the conclusion on {} quotes {missing:?}, which its tables do not hold",
                c.claim
            );
        }
    }
}
