//! Example files as text: three formats, one parser, errors that name the line.
//!
//! - [`Format::Lines`], the format of the benchmark folders: `+ s` is a positive, `- s` a
//!   negative, a lone `+` or `-` the empty string; lines starting with `#` and blank lines are
//!   skipped, and a `#` after the string starts a trailing comment.
//! - [`Format::Sections`], the AlphaRegex format: free text, then a line `++`, positives one per
//!   line, a line `--`, negatives one per line. A string may be written in double quotes; `""` is
//!   the empty string. Blank lines are skipped.
//! - [`Format::JsonLines`]: one object per line, `{"trajectory": "WISG", "label": true}`; other
//!   keys are ignored, blank lines skipped.
//!
//! The functions take `&str`: reading files is the caller's business.

use std::collections::HashMap;

use rerl_lang::Alphabet;

use crate::examples::quote;
use crate::{Examples, SynthError};

/// An example-file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// `+ s` / `- s` lines.
    Lines,
    /// Free text, `++`, positives, `--`, negatives.
    Sections,
    /// JSON Lines with `trajectory` and `label` keys.
    JsonLines,
}

impl Format {
    /// All formats, in the order [`Format::detect`] tries them.
    pub const ALL: [Format; 3] = [Format::Sections, Format::JsonLines, Format::Lines];

    /// The format's short name: `lines`, `sections` or `jsonl`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Lines => "lines",
            Format::Sections => "sections",
            Format::JsonLines => "jsonl",
        }
    }

    /// Guesses the format of `text`: [`Format::Sections`] when some line is `++`, otherwise
    /// judged by the first line that is neither blank nor a `#` comment: `{` starts JSON Lines,
    /// `+` or `-` starts the line format. `None` when no rule applies (an empty text included).
    ///
    /// ```
    /// use rerl_synth::Format;
    /// assert_eq!(Format::detect("# a comment\n+ 01\n- 10\n"), Some(Format::Lines));
    /// assert_eq!(Format::detect("alternating\n++\n01\n--\n00\n"), Some(Format::Sections));
    /// assert_eq!(Format::detect("{\"trajectory\": \"WI\", \"label\": true}"), Some(Format::JsonLines));
    /// assert_eq!(Format::detect("hello"), None);
    /// ```
    pub fn detect(text: &str) -> Option<Format> {
        if text.lines().any(|l| l.trim() == "++") {
            return Some(Format::Sections);
        }
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))?;
        match first.chars().next()? {
            '{' => Some(Format::JsonLines),
            '+' | '-' => Some(Format::Lines),
            _ => None,
        }
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Format {
    type Err = FormatError;

    /// Parses a format name: `lines`, `sections`, `jsonl` (also `json-lines`, `jsonlines`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "lines" => Ok(Format::Lines),
            "sections" => Ok(Format::Sections),
            "jsonl" | "jsonlines" | "json-lines" => Ok(Format::JsonLines),
            _ => Err(FormatError::UnknownFormatName { name: s.to_string() }),
        }
    }
}

/// Errors reading example text; each names its culprit (the line number is 1-based).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FormatError {
    /// The text holds no example at all.
    #[error("no examples (the input is empty or holds only comments and blank lines)")]
    NoExamples,
    /// No format was given and none could be recognised.
    #[error(
        "line {line}: cannot tell the format from {} (expected `+ s`/`- s` lines, a `++`/`--` \
         section file, or JSON Lines); give the format explicitly",
        quote(content)
    )]
    Undetected {
        /// The first significant line.
        line: usize,
        /// Its text.
        content: String,
    },
    /// A line does not fit the format.
    #[error("line {line}: malformed line {}: {reason}", quote(content))]
    Malformed {
        /// The line number.
        line: usize,
        /// The line's text.
        content: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A section file lacks its `++` or `--` line.
    #[error("missing a line {marker:?}: {reason}")]
    MissingMarker {
        /// The missing marker, `++` or `--`.
        marker: &'static str,
        /// Where it was expected.
        reason: String,
    },
    /// An example uses a symbol outside the given alphabet.
    #[error(
        "line {line}: symbol {symbol:?} of {} is not in the alphabet {alphabet:?}",
        quote(string)
    )]
    UnknownSymbol {
        /// The line number.
        line: usize,
        /// The offending symbol.
        symbol: char,
        /// The example string.
        string: String,
        /// The alphabet, printed.
        alphabet: String,
    },
    /// An example uses a character that cannot be a task symbol (an operator, whitespace, ...).
    #[error("line {line}: example {}: {reason}", quote(string))]
    BadSymbol {
        /// The line number.
        line: usize,
        /// The offending character.
        symbol: char,
        /// The example string.
        string: String,
        /// Why the character is rejected.
        reason: String,
    },
    /// A string is both a positive and a negative example.
    #[error(
        "the string {} is both a positive example (line {positive_line}) and a negative \
         example (line {negative_line})",
        quote(string)
    )]
    Contradiction {
        /// The string.
        string: String,
        /// The line where it is positive (the first such line).
        positive_line: usize,
        /// The line where it is negative (the first such line).
        negative_line: usize,
    },
    /// A format name is not one of `lines`, `sections`, `jsonl`.
    #[error("unknown format {name:?} (known: lines, sections, jsonl)")]
    UnknownFormatName {
        /// The name given.
        name: String,
    },
    /// The example set was rejected after parsing.
    #[error(transparent)]
    Examples(#[from] SynthError),
}

impl FormatError {
    /// The line the error is about, when it is about one line.
    pub fn line(&self) -> Option<usize> {
        match self {
            FormatError::Undetected { line, .. }
            | FormatError::Malformed { line, .. }
            | FormatError::UnknownSymbol { line, .. }
            | FormatError::BadSymbol { line, .. } => Some(*line),
            FormatError::Contradiction { negative_line, .. } => Some(*negative_line),
            _ => None,
        }
    }
}

/// One example as read: its label, its string, its 1-based line.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Labelled {
    positive: bool,
    string: String,
    line: usize,
}

/// Parses example text in `format` (detected with [`Format::detect`] when `None`) into
/// [`Examples`] over `alphabet` (the symbols seen, sorted, when `None`).
///
/// ```
/// use rerl_synth::{parse_examples, Format};
/// let text = "# even number of 0s\n+ 00\n+\n- 0\n- 010\n";
/// let examples = parse_examples(text, None, None)?;
/// assert_eq!(examples.positive(), ["00", ""]);
/// assert_eq!(examples.negative(), ["0", "010"]);
/// assert_eq!(examples.alphabet().to_string(), "01");
/// # Ok::<(), rerl_synth::FormatError>(())
/// ```
pub fn parse_examples(
    text: &str,
    format: Option<Format>,
    alphabet: Option<&Alphabet>,
) -> Result<Examples, FormatError> {
    let labelled = read_checked(text, format, alphabet)?;
    check_contradictions(&labelled)?;
    let (positive, negative) = split(labelled);
    let strings = |v: Vec<Labelled>| v.into_iter().map(|e| e.string).collect();
    let (positive, negative) = (strings(positive), strings(negative));
    Ok(match alphabet {
        Some(a) => Examples::new(a.clone(), positive, negative)?,
        None => Examples::from_strings(positive, negative)?,
    })
}

/// Demonstrations read with their lines, for noise-tolerant search: the example set keeps
/// every demonstration ([`Examples::with_multiplicity`]), and each entry's 1-based line is
/// known, so that the examples an answer misclassifies can be named by line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Demonstrations {
    /// Every demonstration, repeats and strings with both labels kept.
    pub examples: Examples,
    /// The line of each entry of `examples.positive()`.
    pub positive_lines: Vec<usize>,
    /// The line of each entry of `examples.negative()`.
    pub negative_lines: Vec<usize>,
}

/// Parses example text as [`parse_examples`] does, but keeps every demonstration with its line
/// (see [`Demonstrations`]): a string given twice is two examples, and a string both positive
/// and negative is allowed. Every other error is the same.
///
/// ```
/// use rerl_synth::parse_demonstrations;
/// let demos = parse_demonstrations("+ 01\n- 0\n+ 01\n- 01\n", None, None)?;
/// assert_eq!(demos.examples.positive(), ["01", "01"]);
/// assert_eq!(demos.positive_lines, [1, 3]);
/// assert_eq!(demos.negative_lines, [2, 4]);
/// assert_eq!(demos.examples.contradiction(), Some("01"));
/// # Ok::<(), rerl_synth::FormatError>(())
/// ```
pub fn parse_demonstrations(
    text: &str,
    format: Option<Format>,
    alphabet: Option<&Alphabet>,
) -> Result<Demonstrations, FormatError> {
    let (positive, negative) = split(read_checked(text, format, alphabet)?);
    let lines = |v: &[Labelled]| v.iter().map(|e| e.line).collect();
    let (positive_lines, negative_lines) = (lines(&positive), lines(&negative));
    let strings = |v: Vec<Labelled>| v.into_iter().map(|e| e.string).collect();
    let (positive, negative) = (strings(positive), strings(negative));
    let examples = match alphabet {
        Some(a) => Examples::with_multiplicity(a.clone(), positive, negative)?,
        None => Examples::from_strings_with_multiplicity(positive, negative)?,
    };
    Ok(Demonstrations {
        examples,
        positive_lines,
        negative_lines,
    })
}

/// The examples of `text`, in order, each with its line, every symbol checked.
fn read_checked(
    text: &str,
    format: Option<Format>,
    alphabet: Option<&Alphabet>,
) -> Result<Vec<Labelled>, FormatError> {
    let format = match format {
        Some(f) => f,
        None => match Format::detect(text) {
            Some(f) => f,
            None => {
                return Err(match first_significant(text) {
                    Some((line, content)) => FormatError::Undetected {
                        line,
                        content: content.to_string(),
                    },
                    None => FormatError::NoExamples,
                })
            }
        },
    };
    let labelled = match format {
        Format::Lines => read_lines(text)?,
        Format::Sections => read_sections(text)?,
        Format::JsonLines => read_json_lines(text)?,
    };
    if labelled.is_empty() {
        return Err(FormatError::NoExamples);
    }
    for example in &labelled {
        check_symbols(example, alphabet)?;
    }
    Ok(labelled)
}

/// The positives and the negatives, each in order.
fn split(labelled: Vec<Labelled>) -> (Vec<Labelled>, Vec<Labelled>) {
    labelled.into_iter().partition(|e| e.positive)
}

fn first_significant(text: &str) -> Option<(usize, &str)> {
    numbered(text).find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
}

/// Lines with their 1-based numbers, without a trailing `\r`.
fn numbered(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

fn malformed(line: usize, content: &str, reason: impl Into<String>) -> FormatError {
    FormatError::Malformed {
        line,
        content: content.to_string(),
        reason: reason.into(),
    }
}

fn read_lines(text: &str) -> Result<Vec<Labelled>, FormatError> {
    let mut out = Vec::new();
    for (line, content) in numbered(text) {
        let trimmed = content.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let positive =
            match trimmed.as_bytes()[0] {
                b'+' => true,
                b'-' => false,
                _ => return Err(malformed(
                    line,
                    content,
                    "expected `+ string`, `- string`, a lone `+`/`-` for the empty string, or a `#` comment",
                )),
            };
        let rest = trimmed[1..].trim_start();
        let mut words = rest.split_whitespace();
        let string = match words.next() {
            None => "",
            Some(w) if w.starts_with('#') => "",
            Some(w) => w,
        };
        if let Some(extra) = words.next() {
            if !(extra.starts_with('#') || (string.is_empty() && rest.starts_with('#'))) {
                return Err(malformed(
                    line,
                    content,
                    format!(
                        "unexpected {} after the string (examples contain no whitespace)",
                        quote(extra)
                    ),
                ));
            }
        }
        out.push(Labelled {
            positive,
            string: string.to_string(),
            line,
        });
    }
    Ok(out)
}

fn read_sections(text: &str) -> Result<Vec<Labelled>, FormatError> {
    #[derive(PartialEq)]
    enum State {
        Preamble,
        Positive,
        Negative,
    }
    let mut state = State::Preamble;
    let mut plus_line = 0;
    let mut out = Vec::new();
    for (line, content) in numbered(text) {
        let trimmed = content.trim();
        match (&state, trimmed) {
            (State::Preamble, "++") => {
                state = State::Positive;
                plus_line = line;
            }
            (State::Preamble, _) => {}
            (State::Positive, "--") => state = State::Negative,
            (_, "++") => return Err(malformed(line, content, "a second `++` line")),
            (State::Negative, "--") => return Err(malformed(line, content, "a second `--` line")),
            (_, "") => {}
            (_, _) => {
                let string = unquote(trimmed).map_err(|reason| malformed(line, content, reason))?;
                out.push(Labelled {
                    positive: state == State::Positive,
                    string: string.to_string(),
                    line,
                });
            }
        }
    }
    match state {
        State::Preamble => Err(FormatError::MissingMarker {
            marker: "++",
            reason: "a section file lists positives after a line `++`".to_string(),
        }),
        State::Positive => Err(FormatError::MissingMarker {
            marker: "--",
            reason: format!("the positives that start after line {plus_line} end with a line `--`"),
        }),
        State::Negative => Ok(out),
    }
}

/// A section-file string: bare, or in double quotes (`""` is the empty string).
fn unquote(s: &str) -> Result<&str, String> {
    let inner = if s.len() >= 2 && s.starts_with('"') && s.ends_with('"') {
        &s[1..s.len() - 1]
    } else {
        s
    };
    if inner.chars().any(char::is_whitespace) {
        return Err("examples contain no whitespace".to_string());
    }
    Ok(inner)
}

#[derive(serde::Deserialize)]
struct JsonExample {
    trajectory: String,
    label: bool,
}

fn read_json_lines(text: &str) -> Result<Vec<Labelled>, FormatError> {
    let mut out = Vec::new();
    for (line, content) in numbered(text) {
        if content.trim().is_empty() {
            continue;
        }
        let example: JsonExample = serde_json::from_str(content).map_err(|e| {
            malformed(
                line,
                content,
                format!("expected {{\"trajectory\": \"...\", \"label\": true|false}}: {e}"),
            )
        })?;
        out.push(Labelled {
            positive: example.label,
            string: example.trajectory,
            line,
        });
    }
    Ok(out)
}

fn check_symbols(example: &Labelled, alphabet: Option<&Alphabet>) -> Result<(), FormatError> {
    for symbol in example.string.chars() {
        match alphabet {
            Some(a) if !a.contains(symbol) => {
                return Err(FormatError::UnknownSymbol {
                    line: example.line,
                    symbol,
                    string: example.string.clone(),
                    alphabet: a.to_string(),
                })
            }
            Some(_) => {}
            None => {
                if let Err(e) = Alphabet::new(symbol.encode_utf8(&mut [0; 4])) {
                    return Err(FormatError::BadSymbol {
                        line: example.line,
                        symbol,
                        string: example.string.clone(),
                        reason: e.to_string(),
                    });
                }
            }
        }
    }
    Ok(())
}

fn check_contradictions(examples: &[Labelled]) -> Result<(), FormatError> {
    // First line of each string under each label; report the contradiction met first in reading order.
    let mut first: [HashMap<&str, usize>; 2] = [HashMap::new(), HashMap::new()];
    for e in examples {
        first[usize::from(e.positive)].entry(&e.string).or_insert(e.line);
        if let Some(&other) = first[usize::from(!e.positive)].get(e.string.as_str()) {
            let this = first[usize::from(e.positive)][e.string.as_str()];
            let (positive_line, negative_line) = if e.positive { (this, other) } else { (other, this) };
            return Err(FormatError::Contradiction {
                string: e.string.clone(),
                positive_line,
                negative_line,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
