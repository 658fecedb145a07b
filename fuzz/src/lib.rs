//! What rerl's fuzz targets feed and what they check.
//!
//! Each `fuzz_targets/<name>.rs` calls the function of the same name here with libFuzzer's bytes.
//! A panic is a finding: either the library panicked on its input, or one of the checks below
//! (round trips, the culprit named by an error, an answer checked with the DFA) failed.
//! `README.md` says how to run them.

use std::collections::BTreeSet;
use std::time::Duration;

use libfuzzer_sys::arbitrary::{self, Unstructured};
use rerl_lang::{Alphabet, Cost, CostModel, Dfa, LangError, Regex};
use rerl_synth::{parse_examples, synthesize, Examples, Format, FormatError, StopReason, SynthOptions};

/// Largest tree (in nodes) compiled to a DFA: determinisation is exponential in the worst case
/// (`(0|1)*1(0|1)(0|1)...`), and a fuzz input that only makes a big automaton finds nothing.
const MAX_COMPILED_NODES: usize = 40;

/// Wall-clock limit of each search in `synth_small`; the inputs are tiny, so nearly every search
/// finishes well before it.
const SEARCH_TIMEOUT: Duration = Duration::from_millis(250);

/// The regex parser, with any printable-ASCII alphabet (`Regex::parse_any`) on the whole text,
/// and with the alphabet of the first line (`Regex::parse`) on the rest when that line is one.
///
/// A parsed regex prints back (`Display` and `to_ascii`) to text that parses to the same tree,
/// its simplified and flattened forms denote the same language (DFA equivalence), the DFA agrees
/// with the tree-walking matcher on every short string, and compiling over an alphabet that lacks
/// one of its symbols names that symbol. An error names its culprit: the character at the
/// position it gives is the symbol, operator or parenthesis it reports, and its message states
/// that position.
pub fn regex_parse(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    check_regex_text(&text, None);
    if let Some((first, rest)) = text.split_once('\n') {
        if let Ok(alphabet) = Alphabet::new(first) {
            check_regex_text(rest, Some(&alphabet));
        }
    }
}

fn parse_regex(text: &str, alphabet: Option<&Alphabet>) -> Result<Regex, LangError> {
    match alphabet {
        Some(a) => Regex::parse(text, a),
        None => Regex::parse_any(text),
    }
}

fn check_regex_text(text: &str, alphabet: Option<&Alphabet>) {
    match parse_regex(text, alphabet) {
        Ok(r) => check_regex(&r, alphabet),
        Err(e) => check_parse_error(&e, text),
    }
}

fn check_regex(r: &Regex, alphabet: Option<&Alphabet>) {
    for printed in [r.to_string(), r.to_ascii()] {
        let back = parse_regex(&printed, alphabet)
            .unwrap_or_else(|e| panic!("{r:?} printed as {printed:?} does not parse back: {e}"));
        assert_eq!(&back, r, "printed as {printed:?}");
    }
    let flat = r.flatten();
    for model in [CostModel::table2(), CostModel::table4(), CostModel::uniform()] {
        assert_eq!(
            model.cost(&flat),
            model.cost(r),
            "flatten changed the cost of {r}"
        );
    }
    if r.size() > MAX_COMPILED_NODES {
        return;
    }
    let symbols: BTreeSet<char> = r.symbols().into_iter().collect();
    let own: String = symbols.iter().collect();
    let alphabet = match alphabet {
        Some(a) => a.clone(),
        None => Alphabet::new(&own).expect("parse_any accepts only valid symbols"),
    };
    let dfa = r
        .compile(&alphabet)
        .unwrap_or_else(|e| panic!("{r} does not compile over {alphabet}: {e}"));
    for other in [r.simplify(), flat] {
        let d = other.compile(&alphabet).expect("same symbols");
        assert!(
            dfa.equivalent(&d).expect("same alphabet"),
            "{r} and {other} differ"
        );
    }
    for s in short_strings(alphabet.symbols(), 4) {
        assert_eq!(dfa.is_match(&s), r.matches_naive(&s), "{r} on {s:?}");
    }
    if let Some(&missing) = symbols.iter().next_back() {
        let fewer: String = own.chars().filter(|&c| c != missing).collect();
        let fewer = Alphabet::new(&fewer).expect("a subset of an alphabet");
        match r.compile(&fewer) {
            Err(LangError::SymbolNotInAlphabet { symbol, .. }) => {
                assert!(
                    symbols.contains(&symbol) && !fewer.contains(symbol),
                    "{r}: {symbol:?}"
                )
            }
            other => panic!("{r} over {fewer}: {other:?}"),
        }
    }
}

/// Every string over the first three of `symbols` of length at most `max_len`.
fn short_strings(symbols: &[char], max_len: usize) -> Vec<String> {
    rerl_lang::strings_up_to(&symbols[..symbols.len().min(3)], max_len)
}

fn check_parse_error(e: &LangError, text: &str) {
    let chars: Vec<char> = text.chars().collect();
    let shown = e.to_string();
    let at = |position: usize| chars.get(position).copied();
    let states_position = |position: usize| {
        assert!(shown.contains(&format!("position {position}")), "{shown}");
    };
    // The error names the character at `position` and says where it is.
    let names_char_at = |c: char, position: usize| {
        assert_eq!(at(position), Some(c), "{shown}");
        assert!(shown.contains(&format!("{c:?}")), "{shown}");
        states_position(position);
    };
    match e {
        LangError::UnknownSymbol { symbol, position, .. }
        | LangError::ReservedChar { symbol, position, .. } => names_char_at(*symbol, *position),
        LangError::DanglingOperator {
            operator, position, ..
        } => names_char_at(*operator, *position),
        LangError::UnbalancedParen {
            position, unclosed, ..
        } => {
            assert_eq!(at(*position), Some(if *unclosed { '(' } else { ')' }), "{shown}");
            states_position(*position);
        }
        LangError::TooDeep { position, .. } => {
            assert!(*position < chars.len(), "{shown}");
            states_position(*position);
        }
        LangError::EmptyRegex { .. } => assert!(text.trim().is_empty(), "{shown}"),
        other => panic!("the parser gave an unexpected error for {text:?}: {other:?}"),
    }
}

/// The cost model's textual form (`CostModel::parse`).
///
/// A parsed model prints back (`Display`) to text that parses to the same model, and holds the
/// value the text gives for every key it names (the presets aside). An error is a
/// `BadCostModel` whose message carries its reason.
pub fn cost_model(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match CostModel::parse(&text) {
        Ok(m) => {
            let printed = m.to_string();
            assert_eq!(
                CostModel::parse(&printed),
                Ok(m),
                "{text:?} printed as {printed:?}"
            );
            if ["table2", "table4", "uniform"].contains(&text.trim()) {
                return;
            }
            for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                let (key, value) = part.split_once('=').expect("parsed parts are key=value");
                let value: Cost = value.trim().parse().expect("parsed values are integers");
                let field = match key.trim() {
                    "symbol" => m.symbol,
                    "epsilon" => m.epsilon,
                    "empty" => m.empty,
                    "concat" => m.concat,
                    "union" => m.union,
                    "star" => m.star,
                    "option" => m.option,
                    other => panic!("{text:?} parsed with the unknown key {other:?}"),
                };
                assert_eq!(field, value, "{text:?}: {key}");
            }
            for r in ["a", "ab", "abc|b", "(a|b)*c?", "(ε|∅)**"] {
                let r = Regex::parse_any(r).expect("valid");
                let expected = reference_cost(&m, &r).min(u64::from(Cost::MAX));
                assert_eq!(u64::from(m.cost(&r)), expected, "{r} under {m:?}");
            }
        }
        Err(LangError::BadCostModel { reason, .. }) => {
            assert!(!reason.is_empty());
            let shown = CostModel::parse(&text).unwrap_err().to_string();
            assert!(shown.contains(&reason), "{shown}");
        }
        Err(other) => panic!("{text:?}: unexpected error {other:?}"),
    }
}

/// The cost of `r` under `m` without overflow: the sum over its nodes, an n-ary node priced as
/// `n - 1` binary ones.
fn reference_cost(m: &CostModel, r: &Regex) -> u64 {
    let sum = |v: &[Regex], price: Cost| {
        v.iter().map(|e| reference_cost(m, e)).sum::<u64>() + u64::from(price) * (v.len().max(1) - 1) as u64
    };
    match r {
        Regex::Empty => m.empty.into(),
        Regex::Epsilon => m.epsilon.into(),
        Regex::Symbol(_) => m.symbol.into(),
        Regex::Concat(v) => sum(v, m.concat),
        Regex::Union(v) => sum(v, m.union),
        Regex::Star(e) => reference_cost(m, e) + u64::from(m.star),
        Regex::Option(e) => reference_cost(m, e) + u64::from(m.option),
    }
}

/// The example-file formats (`parse_examples`, `Format::detect`).
///
/// The first byte picks the format (detected, lines, sections, JSON Lines) and the alphabet (the
/// symbols seen, `01`, `WISG`); the rest is the text. Detection agrees with naming the detected
/// format. Parsed examples are non-empty, use the alphabet, contradict nowhere, and read back the
/// same after being written in each format. An error names its line (within the text, and in its
/// message) and its culprit (the line's text, the symbol and its string, both lines of a
/// contradiction).
pub fn example_formats(data: &[u8]) {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    let format = [
        None,
        Some(Format::Lines),
        Some(Format::Sections),
        Some(Format::JsonLines),
    ][usize::from(selector % 4)];
    let alphabet = match (selector / 4) % 3 {
        0 => None,
        1 => Some(Alphabet::new("01").expect("valid")),
        _ => Some(Alphabet::new("WISG").expect("valid")),
    };
    let result = parse_examples(&text, format, alphabet.as_ref());
    let used = format.or_else(|| Format::detect(&text));
    if format.is_none() {
        match used {
            Some(f) => assert_eq!(result, parse_examples(&text, Some(f), alphabet.as_ref()), "{f}"),
            None => assert!(
                matches!(
                    result,
                    Err(FormatError::Undetected { .. } | FormatError::NoExamples)
                ),
                "{result:?}"
            ),
        }
    }
    match result {
        Ok(ex) => check_examples(&ex, alphabet.as_ref()),
        Err(e) => check_format_error(&e, &text, used),
    }
}

fn check_examples(ex: &Examples, alphabet: Option<&Alphabet>) {
    assert!(!ex.positive().is_empty() || !ex.negative().is_empty());
    if let Some(a) = alphabet {
        assert_eq!(ex.alphabet(), a);
    }
    for s in ex.positive().iter().chain(ex.negative()) {
        ex.alphabet().check(s).expect("examples use their alphabet");
    }
    assert!(ex.positive().iter().all(|s| !ex.negative().contains(s)));
    for format in Format::ALL {
        // A lines-format string cannot start with `#` (it would start a comment).
        if format == Format::Lines
            && ex
                .positive()
                .iter()
                .chain(ex.negative())
                .any(|s| s.starts_with('#'))
        {
            continue;
        }
        let written = write_examples(ex, format);
        assert_eq!(Format::detect(&written), Some(format), "{written:?}");
        let back = parse_examples(&written, Some(format), Some(ex.alphabet()))
            .unwrap_or_else(|e| panic!("{format} text {written:?} does not read back: {e}"));
        assert_eq!(&back, ex, "{written:?}");
    }
}

/// `ex` as text in `format`.
fn write_examples(ex: &Examples, format: Format) -> String {
    let labelled = || {
        let pos = ex.positive().iter().map(|s| (true, s));
        pos.chain(ex.negative().iter().map(|s| (false, s)))
    };
    match format {
        Format::Lines => labelled()
            .map(|(p, s)| format!("{} {s}\n", if p { '+' } else { '-' }))
            .collect(),
        Format::Sections => {
            let quoted = |v: &[String]| v.iter().map(|s| format!("\"{s}\"\n")).collect::<String>();
            format!(
                "written back\n++\n{}--\n{}",
                quoted(ex.positive()),
                quoted(ex.negative())
            )
        }
        Format::JsonLines => labelled()
            .map(|(p, s)| {
                let escaped = s.replace('\\', "\\\\").replace('"', "\\\"");
                format!("{{\"trajectory\": \"{escaped}\", \"label\": {p}}}\n")
            })
            .collect(),
    }
}

fn check_format_error(e: &FormatError, text: &str, format: Option<Format>) {
    let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    let shown = e.to_string();
    let names_line = |line: usize| {
        assert!(
            (1..=lines.len()).contains(&line),
            "line {line} of {}: {shown}",
            lines.len()
        );
        assert!(shown.contains(&format!("line {line}")), "{shown}");
    };
    if let Some(line) = e.line() {
        names_line(line);
    }
    match e {
        FormatError::NoExamples => {}
        FormatError::Undetected { line, content } | FormatError::Malformed { line, content, .. } => {
            assert_eq!(lines[line - 1], content, "{shown}");
        }
        FormatError::UnknownSymbol {
            symbol,
            string,
            alphabet,
            ..
        } => {
            assert!(string.contains(*symbol) && !alphabet.contains(*symbol), "{shown}");
            assert!(shown.contains(&format!("{symbol:?}")), "{shown}");
        }
        FormatError::BadSymbol { symbol, string, .. } => {
            assert!(string.contains(*symbol), "{shown}");
            assert!(Alphabet::new(&symbol.to_string()).is_err(), "{shown}");
        }
        FormatError::Contradiction {
            positive_line,
            negative_line,
            ..
        } => {
            names_line(*positive_line);
            names_line(*negative_line);
        }
        FormatError::MissingMarker { marker, .. } => {
            assert_eq!(format, Some(Format::Sections), "{shown}");
            if *marker == "++" {
                assert!(lines.iter().all(|l| l.trim() != "++"), "{shown}");
            }
        }
        other => panic!("parse_examples gave an error that names no line: {other:?}"),
    }
}

/// One tiny synthesis problem decoded from fuzz bytes.
#[derive(Debug)]
struct Problem {
    examples: Examples,
    options: SynthOptions,
}

fn decode_problem(u: &mut Unstructured<'_>) -> arbitrary::Result<Option<Problem>> {
    let symbols: Vec<char> = "abc".chars().take(u.int_in_range(1..=3)?).collect();
    let string = |u: &mut Unstructured<'_>| -> arbitrary::Result<String> {
        let len = u.int_in_range(0..=5)?;
        (0..len).map(|_| u.choose(&symbols).copied()).collect()
    };
    let mut positive = Vec::new();
    let mut negative = Vec::new();
    for _ in 0..u.int_in_range(0..=4)? {
        positive.push(string(u)?);
    }
    for _ in 0..u.int_in_range(0..=4)? {
        let s = string(u)?;
        if !positive.contains(&s) {
            negative.push(s);
        }
    }
    let alphabet = Alphabet::new(&symbols.iter().collect::<String>()).expect("valid");
    let examples = Examples::new(alphabet, positive, negative).expect("no contradiction, known symbols");
    let cost = match u.int_in_range(0..=3)? {
        0 => CostModel::table2(),
        1 => CostModel::table4(),
        2 => CostModel::uniform(),
        _ => {
            // Mostly small prices; now and then a zero (an input error) or a huge one.
            let price = |u: &mut Unstructured<'_>| -> arbitrary::Result<Cost> {
                Ok(match u.arbitrary::<u8>()? {
                    b @ 0..=239 => Cost::from(b % 41),
                    _ => u.arbitrary()?,
                })
            };
            // A common factor, now and then a huge one, moves the gcd of the prices.
            let factor: Cost = match u.arbitrary::<u8>()? {
                0..=191 => 1,
                b @ 192..=247 => Cost::from(b - 190),
                _ => u.arbitrary::<Cost>()?.max(1),
            };
            let price = |u: &mut Unstructured<'_>| -> arbitrary::Result<Cost> {
                Ok(price(u)?.saturating_mul(factor))
            };
            CostModel {
                symbol: price(u)?,
                epsilon: price(u)?,
                empty: price(u)?,
                concat: price(u)?,
                union: price(u)?,
                star: price(u)?,
                option: price(u)?,
            }
        }
    };
    let mut options = SynthOptions::new(cost);
    options.top_k = u.int_in_range(1..=3)?;
    options.limits.timeout = Some(SEARCH_TIMEOUT);
    if u.ratio(1, 4)? {
        options.limits.max_cost = Some(u.arbitrary()?);
    }
    if u.ratio(1, 4)? {
        options.noise_lambda = Some(u.int_in_range(1..=40)?);
    }
    if u.ratio(1, 4)? {
        options.prune_after_bytes = Some(0);
    }
    Ok(Some(Problem { examples, options }))
}

/// Synthesis on tiny inputs (up to 3 symbols, 4 positives, 4 negatives, strings of length <= 5),
/// under the presets or arbitrary prices, with top-K, a cost limit, noise tolerance or forced
/// pruning drawn from the bytes.
///
/// Every solution is checked with its own DFA: it is consistent with every example (without
/// noise tolerance) or misclassifies exactly the `errors` it reports, its cost is the model's
/// cost of its tree and within `max_cost`, solutions come cheapest first (by objective) and are
/// pairwise distinct on the infix closure, and `Found` means `top_k` of them. The same problem
/// with forced pruning, and with every price tripled, gives the same (tripled) costs. A search
/// errs only for a zero price.
pub fn synth_small(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(Some(Problem { examples, options })) = decode_problem(&mut u) else {
        return;
    };
    if std::env::var_os("RERL_FUZZ_SHOW").is_some() {
        eprintln!("{examples:?} under {options:?}");
    }
    let outcome = match synthesize(&examples, &options) {
        Ok(o) => o,
        Err(rerl_synth::SynthError::ZeroCost { node }) => {
            let shown = rerl_synth::SynthError::ZeroCost { node }.to_string();
            assert!(shown.contains(node), "{shown}");
            return;
        }
        Err(e) => panic!("{examples:?} under {:?}: {e}", options.cost),
    };
    let model = options.cost;
    let alphabet = examples.alphabet();
    let all: Vec<&String> = examples.positive().iter().chain(examples.negative()).collect();
    // The infix closure, ε included even without examples.
    let mut universe: BTreeSet<String> = all
        .iter()
        .flat_map(|s| (0..=s.len()).flat_map(move |i| (i..=s.len()).map(move |j| s[i..j].to_string())))
        .collect();
    universe.insert(String::new());
    let mut dfas: Vec<Dfa> = Vec::new();
    let mut last_objective = 0u64;
    for sol in &outcome.solutions {
        let dfa = sol
            .regex
            .compile(alphabet)
            .expect("a solution uses the examples' symbols");
        let errors = examples.positive().iter().filter(|s| !dfa.is_match(s)).count()
            + examples.negative().iter().filter(|s| dfa.is_match(s)).count();
        match options.noise_lambda {
            None => assert_eq!(errors, 0, "{} is inconsistent with {examples:?}", sol.regex),
            Some(_) => assert_eq!(errors, sol.errors, "{}", sol.regex),
        }
        assert_eq!(model.cost(&sol.regex), sol.cost, "{} under {model:?}", sol.regex);
        if let Some(max) = options.limits.max_cost {
            assert!(sol.cost <= max, "{} costs {} > {max}", sol.regex, sol.cost);
        }
        let objective = u64::from(sol.cost) + u64::from(options.noise_lambda.unwrap_or(0)) * errors as u64;
        assert!(
            objective >= last_objective,
            "solutions out of order: {:?}",
            outcome.solutions
        );
        last_objective = objective;
        for (other, d) in outcome.solutions.iter().zip(&dfas) {
            assert!(
                universe.iter().any(|w| dfa.is_match(w) != d.is_match(w)),
                "{} and {} agree on every infix",
                sol.regex,
                other.regex
            );
        }
        dfas.push(dfa);
    }
    match outcome.stop_reason {
        StopReason::Found => assert_eq!(outcome.solutions.len(), options.top_k),
        StopReason::Cancelled => panic!("cancelled without a cancel flag"),
        // With noise tolerance a limit may stop a search holding K answers not yet proven best;
        // a cost limit only when the K-th objective lies beyond it (else the level past the
        // limit proves them).
        StopReason::MaxCost if options.noise_lambda.is_some() && outcome.solutions.len() == options.top_k => {
            assert!(
                last_objective > u64::from(options.limits.max_cost.unwrap_or(Cost::MAX)),
                "MaxCost with K answers proven by the limit: {examples:?} under {options:?}: {:?}",
                outcome.solutions
            )
        }
        _ if options.noise_lambda.is_some() => {}
        _ => assert!(
            outcome.solutions.len() < options.top_k,
            "{:?} with {} solutions: {examples:?} under {options:?}: {:?}",
            outcome.stop_reason,
            options.top_k,
            outcome.solutions
        ),
    }
    let finished =
        |o: &rerl_synth::Outcome| matches!(o.stop_reason, StopReason::Found | StopReason::Exhausted);
    if !finished(&outcome) {
        return;
    }
    let costs = |o: &rerl_synth::Outcome| o.solutions.iter().map(|s| u64::from(s.cost)).collect::<Vec<_>>();
    if options.noise_lambda.is_none() && options.prune_after_bytes != Some(0) {
        let mut pruned = options.clone();
        pruned.prune_after_bytes = Some(0);
        let other = synthesize(&examples, &pruned).expect("same input");
        if finished(&other) {
            assert_eq!(
                costs(&other),
                costs(&outcome),
                "forced pruning changed the costs of {examples:?} under {options:?}:\n{:?}\n{:?}",
                other.solutions,
                outcome.solutions
            );
        }
    }
    let triple = |c: Cost| c.checked_mul(3);
    let tripled = (|| {
        Some(CostModel {
            symbol: triple(model.symbol)?,
            epsilon: triple(model.epsilon)?,
            empty: triple(model.empty)?,
            concat: triple(model.concat)?,
            union: triple(model.union)?,
            star: triple(model.star)?,
            option: triple(model.option)?,
        })
    })();
    let largest = outcome.solutions.iter().map(|s| s.cost).max().unwrap_or(0);
    if let (Some(tripled), None, Some(_)) = (tripled, options.limits.max_cost, triple(largest)) {
        let mut scaled = options.clone();
        scaled.cost = tripled;
        scaled.noise_lambda = options.noise_lambda.map(|l| l * 3);
        let other = synthesize(&examples, &scaled).expect("same input, prices >= 1");
        if finished(&other) {
            let expected: Vec<u64> = costs(&outcome).iter().map(|c| c * 3).collect();
            assert_eq!(
                costs(&other),
                expected,
                "tripling every price did not triple the costs of {examples:?} under {options:?}"
            );
        }
    }
}
