//! `rerl infer`: synthesize a minimal-cost regex from an example file.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use rerl_lang::{Alphabet, Cost, CostModel};
use rerl_synth::{
    parse_demonstrations, parse_examples, synthesize, Demonstrations, Examples, Format, Incremental,
    OnProgress, Outcome, Progress, Solution, StopReason, SynthOptions,
};

use crate::input::{self, Source, COST_HELP};

/// Input formats, as `--format` spells them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// `+ s` / `- s` lines; a lone `+` or `-` is the empty string; `#` starts a comment.
    Lines,
    /// Free text, a line `++`, positives, a line `--`, negatives; `""` is the empty string.
    Sections,
    /// JSON Lines: `{"trajectory": "WISG", "label": true}` per line.
    Jsonl,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Lines => Format::Lines,
            FormatArg::Sections => Format::Sections,
            FormatArg::Jsonl => Format::JsonLines,
        }
    }
}

/// `--incremental`: when to search a subset of the examples first.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum IncrementalArg {
    /// When the split tables of every example would take more than 32 MiB (and for the
    /// trimming and the consistent search that --noise runs first).
    Auto,
    /// Whenever it is exact (one solution).
    Always,
    /// Never: search the infix closure of every example at once (with --noise, no trimming).
    Never,
}

impl From<IncrementalArg> for Incremental {
    fn from(m: IncrementalArg) -> Incremental {
        match m {
            IncrementalArg::Auto => Incremental::Auto,
            IncrementalArg::Always => Incremental::Always,
            IncrementalArg::Never => Incremental::Never,
        }
    }
}

/// Arguments of `rerl infer`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Input formats (detected unless --format is given):\n  \
    lines     + 0101      one example per line; `+` positive, `-` negative,\n            \
    - 011       a lone `+` or `-` is the empty string, `#` starts a comment\n  \
    sections  free text, then a line `++`, positives one per line, a line `--`,\n            \
    negatives one per line; strings may be quoted, \"\" is the empty string\n  \
    jsonl     {\"trajectory\": \"WISG\", \"label\": true} per line\n\n\
    Examples:\n  \
    rerl infer examples.txt\n  \
    rerl infer --cost table4 --alphabet WISG --top-k 3 demos.jsonl\n  \
    printf '+ 01\\n+ 0101\\n- 0\\n' | rerl infer --json -\n  \
    rerl infer --noise 200 --cost table4 noisy.txt\n\n\
    With --noise LAMBDA the search minimises cost + LAMBDA x errors instead of requiring\n\
    consistency: every line is one demonstration (a string given twice counts twice, and a\n\
    string may be both positive and negative), and each solution lists the lines it\n\
    misclassifies (in --json: `errors` and `misclassified`, a list of {\"line\", \"label\"},\n\
    `label` true for a positive the regex rejects, false for a negative it accepts).\n\n\
    Exit status: 0 when the requested solutions were found (with --noise: proven to have the\n\
    least objective), 1 when a limit (--max-cost, --timeout, memory) stopped the search first,\n\
    2 for bad input or usage.")]
pub struct Args {
    /// Example file, or `-` for standard input.
    #[arg(value_name = "FILE|-")]
    pub file: PathBuf,
    /// Input format (default: detected from the text).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    #[arg(long, default_value = "table2", value_parser = input::cost_model, help = COST_HELP)]
    pub cost: CostModel,
    /// Task symbols, in order (default: the symbols seen in the examples).
    #[arg(long, value_parser = input::alphabet, value_name = "SYMBOLS")]
    pub alphabet: Option<Alphabet>,
    /// Return the K cheapest solutions that differ on the infix closure of the examples.
    #[arg(long, default_value_t = 1, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub top_k: u32,
    /// Stop once every regex up to this cost has been considered.
    #[arg(long, value_name = "N")]
    pub max_cost: Option<Cost>,
    /// Wall-clock limit in seconds (0 for none).
    #[arg(long, default_value_t = 60.0, value_name = "SECS")]
    pub timeout: f64,
    /// Worker threads for the search (default: all cores); the result is the same for any count.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
    /// Memory limit of the search in MiB: tables, stored languages and buffers (0 for none).
    #[arg(long, default_value_t = 768, value_name = "MIB")]
    pub max_memory: u64,
    /// Noise tolerance: minimise cost + LAMBDA x misclassified demonstrations, a whole number
    /// >= 0 (`200` or `200.0`), instead of requiring every example to be classified right.
    #[arg(long, value_name = "LAMBDA", value_parser = noise_lambda)]
    pub noise: Option<Cost>,
    /// Search a growing subset of the examples first (same cost or objective; one solution):
    /// auto does so when the examples' split tables would pass 32 MiB, and always for the
    /// trimming and the consistent search that --noise runs first (never: neither).
    #[arg(long, value_enum, default_value_t = IncrementalArg::Auto)]
    pub incremental: IncrementalArg,
    /// Print a line per finished cost level, budgeted search and incremental round to standard
    /// error.
    #[arg(long, short)]
    pub verbose: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `rerl infer`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let source = Source::new(&args.file);
    let text = source.read()?;
    let format = args.format.map(Format::from);
    // Without noise the examples are a set (a contradiction is an error naming both lines);
    // with it every line is a demonstration, kept with its line for the report.
    let input = match args.noise {
        None => {
            Input::Set(parse_examples(&text, format, args.alphabet.as_ref()).with_context(|| source.name())?)
        }
        Some(_) => Input::Demonstrations(
            parse_demonstrations(&text, format, args.alphabet.as_ref()).with_context(|| source.name())?,
        ),
    };
    let options = options(args)?;
    let outcome = synthesize(input.examples(), &options)
        .with_context(|| format!("synthesizing from {}", source.name()))?;
    let wrong = outcome
        .solutions
        .iter()
        .map(|s| input.misclassified(s))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if args.json {
        println!("{}", json(&outcome, &wrong, args.noise));
    } else {
        print_human(&outcome, &wrong, args.top_k, args.noise);
    }
    if let Some(why) = too_large(&outcome, &options) {
        eprintln!("rerl: {why}");
    }
    Ok(exit_code(&outcome))
}

/// What `infer` searches: an example set, or demonstrations with their lines (`--noise`).
enum Input {
    Set(Examples),
    Demonstrations(Demonstrations),
}

impl Input {
    fn examples(&self) -> &Examples {
        match self {
            Input::Set(e) => e,
            Input::Demonstrations(d) => &d.examples,
        }
    }

    /// The demonstrations `solution` gets wrong, in line order. Without noise a solution is
    /// consistent by construction, so there are none.
    fn misclassified(&self, solution: &Solution) -> anyhow::Result<Vec<Wrong>> {
        let Input::Demonstrations(d) = self else {
            return Ok(Vec::new());
        };
        let wrong = d
            .examples
            .misclassified(&solution.regex)
            .with_context(|| format!("checking {} against the demonstrations", solution.regex))?;
        let mut out: Vec<Wrong> = wrong
            .positive
            .iter()
            .map(|&i| Wrong {
                line: d.positive_lines[i],
                label: true,
            })
            .chain(wrong.negative.iter().map(|&i| Wrong {
                line: d.negative_lines[i],
                label: false,
            }))
            .collect();
        out.sort_by_key(|w| w.line);
        Ok(out)
    }
}

/// A misclassified demonstration: its line in the input and the label it was given.
#[derive(Debug, Clone, Copy, serde::Serialize)]
struct Wrong {
    line: usize,
    label: bool,
}

/// Parses `--noise`: a whole number of cost units, written as an integer or a whole float, as
/// `rerl.infer(..., noise=)` takes it.
fn noise_lambda(text: &str) -> Result<Cost, String> {
    if let Ok(n) = text.trim().parse::<Cost>() {
        return Ok(n);
    }
    let x: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number (LAMBDA is a whole number >= 0, such as 200)"))?;
    if !x.is_finite() || x < 0.0 {
        return Err(format!(
            "{text} is negative or not finite; LAMBDA is a whole number >= 0"
        ));
    }
    if x.fract() != 0.0 {
        return Err(format!(
            "{text} is not a whole number; costs are whole, so LAMBDA is too (such as 200)"
        ));
    }
    if x > Cost::MAX as f64 {
        return Err(format!("{text} is larger than the largest cost, {}", Cost::MAX));
    }
    Ok(x as Cost)
}

fn options(args: &Args) -> anyhow::Result<SynthOptions> {
    let mut options = SynthOptions::new(args.cost);
    options.top_k = args.top_k as usize;
    options.noise_lambda = args.noise;
    options.limits.max_cost = args.max_cost;
    options.limits.timeout = if args.timeout == 0.0 {
        None
    } else {
        let limit = Duration::try_from_secs_f64(args.timeout)
            .with_context(|| format!("--timeout {} is not a number of seconds", args.timeout))?;
        Some(limit)
    };
    options.threads = args.threads.map(|t| t as usize);
    options.limits.max_bytes = match args.max_memory {
        0 => None,
        mib => Some(
            usize::try_from(mib)
                .ok()
                .and_then(|m| m.checked_mul(1 << 20))
                .with_context(|| {
                    format!("--max-memory {mib} MiB does not fit this machine's address space")
                })?,
        ),
    };
    options.incremental = args.incremental.into();
    if args.verbose {
        options.on_progress = Some(OnProgress::new(report));
    }
    Ok(options)
}

/// One line per finished level (a budgeted restart or an incremental round, announced first,
/// starts again from the cheapest level).
fn report(progress: &Progress) {
    match *progress {
        Progress::Level { cost, languages } => {
            eprintln!("rerl: cost level {cost} done, {languages} languages stored")
        }
        Progress::Round {
            round,
            searched,
            examples,
        } => eprintln!(
            "rerl: round {round} of the incremental search, on {searched} of the {examples} examples"
        ),
        Progress::Budget { budget } => eprintln!(
            "rerl: no solution within the plain search's memory; searching again with cost budget {budget}"
        ),
        _ => {}
    }
}

/// Why a search stopped on memory before it began: its universe's split tables, estimated from
/// the infix count, are over the memory limit.
fn too_large(outcome: &Outcome, options: &SynthOptions) -> Option<String> {
    let stats = &outcome.stats;
    let limit = options.limits.max_bytes?;
    if outcome.stop_reason != StopReason::Memory || stats.languages > 0 || stats.table_bytes <= limit as u64 {
        return None;
    }
    let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
    Some(format!(
        "the examples have {} distinct infixes; their split tables would take about {:.0} MiB, over \
         the memory limit of {:.0} MiB (shorter or fewer examples fit, or raise --max-memory)",
        stats.infixes,
        mib(stats.table_bytes),
        mib(limit as u64)
    ))
}

/// 0 when every requested solution was found (or all that exist), 1 when a limit came first.
fn exit_code(outcome: &Outcome) -> ExitCode {
    let complete = matches!(outcome.stop_reason, StopReason::Found | StopReason::Exhausted);
    if complete && !outcome.solutions.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// `1 round`, `3 rounds`.
fn counted(n: u64, noun: &str) -> String {
    match n {
        1 => format!("1 {noun}"),
        n => format!("{n} {noun}s"),
    }
}

fn stop_reason_name(reason: StopReason) -> String {
    serde_json::to_value(reason)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{reason:?}"))
}

/// The `--json` object; fields in the documented order.
#[derive(serde::Serialize)]
struct Report {
    regex: Option<String>,
    cost: Option<Cost>,
    stop_reason: StopReason,
    solutions: Vec<SolutionReport>,
    stats: StatsReport,
}

#[derive(serde::Serialize)]
struct SolutionReport {
    regex: String,
    cost: Cost,
    /// Demonstrations it misclassifies (0 without noise tolerance).
    errors: usize,
    misclassified: Vec<Wrong>,
    /// With --noise: `cost + LAMBDA · errors`, what the search minimises.
    #[serde(skip_serializing_if = "Option::is_none")]
    objective: Option<u64>,
}

#[derive(serde::Serialize)]
struct StatsReport {
    infixes: usize,
    languages: usize,
    millis: u64,
    table_bytes: u64,
    rounds: u32,
    examples_searched: usize,
    /// With --noise: the least objective proven (the answer's when `found`).
    #[serde(skip_serializing_if = "Option::is_none")]
    lower_bound: Option<u64>,
    /// With --noise: demonstrations every regex gets wrong (a string with both labels).
    #[serde(skip_serializing_if = "Option::is_none")]
    unavoidable_errors: Option<usize>,
    /// With --noise and one solution: the consistent search that ran first.
    #[serde(skip_serializing_if = "Option::is_none")]
    consistent_first: Option<rerl_synth::ConsistentFirst>,
    /// With --noise and one solution: the trimming stage that ran before it.
    #[serde(skip_serializing_if = "Option::is_none")]
    trimmed: Option<rerl_synth::Trimmed>,
    /// With --noise and one solution: polishing, after a limit ended the search unproven.
    #[serde(skip_serializing_if = "Option::is_none")]
    polished: Option<rerl_synth::Polished>,
}

/// `cost + LAMBDA · errors` under --noise.
fn objective(s: &rerl_synth::Solution, noise: Option<Cost>) -> Option<u64> {
    noise.map(|l| s.objective(l))
}

fn json(outcome: &Outcome, wrong: &[Vec<Wrong>], noise: Option<Cost>) -> String {
    let solutions: Vec<SolutionReport> = outcome
        .solutions
        .iter()
        .zip(wrong)
        .map(|(s, w)| SolutionReport {
            regex: s.regex.to_string(),
            cost: s.cost,
            errors: s.errors,
            misclassified: w.clone(),
            objective: objective(s, noise),
        })
        .collect();
    let report = Report {
        regex: solutions.first().map(|s| s.regex.clone()),
        cost: solutions.first().map(|s| s.cost),
        stop_reason: outcome.stop_reason,
        solutions,
        stats: StatsReport {
            infixes: outcome.stats.infixes,
            languages: outcome.stats.languages,
            millis: outcome.stats.millis,
            table_bytes: outcome.stats.table_bytes,
            rounds: outcome.stats.rounds,
            examples_searched: outcome.stats.examples_searched,
            lower_bound: outcome.stats.lower_bound,
            unavoidable_errors: outcome
                .stats
                .lower_bound
                .map(|_| outcome.stats.unavoidable_errors),
            consistent_first: outcome.stats.consistent_first,
            trimmed: outcome.stats.trimmed,
            polished: outcome.stats.polished,
        },
    };
    serde_json::to_string(&report).expect("a report of strings and numbers serializes")
}

/// `3 errors: lines 4 (+), 9 (-), 12 (-)`; `+` a positive rejected, `-` a negative accepted.
fn errors_text(wrong: &[Wrong]) -> String {
    let lines: Vec<String> = wrong
        .iter()
        .map(|w| format!("{} ({})", w.line, if w.label { '+' } else { '-' }))
        .collect();
    match wrong.len() {
        0 => "0 errors".to_string(),
        1 => format!("1 error: line {}", lines[0]),
        n => format!("{n} errors: lines {}", lines.join(", ")),
    }
}

fn print_human(outcome: &Outcome, wrong: &[Vec<Wrong>], top_k: u32, noise: Option<Cost>) {
    let stats = &outcome.stats;
    let reason = stop_reason_name(outcome.stop_reason);
    match outcome.solutions.as_slice() {
        [] => println!(
            "no regex found: stopped by {reason} after cost level {}",
            stats.max_level
        ),
        [only] => {
            println!("{}", only.regex);
            println!("cost: {}", only.cost);
            if let Some(o) = objective(only, noise) {
                println!("{}", errors_text(&wrong[0]));
                println!("objective: {o}");
            }
        }
        many => {
            for (i, s) in many.iter().enumerate() {
                let errors = match objective(s, noise) {
                    Some(o) => format!(", {}, objective {o}", errors_text(&wrong[i])),
                    None => String::new(),
                };
                println!("{:>3}. {}  (cost {}{errors})", i + 1, s.regex, s.cost);
            }
        }
    }
    let found = outcome.solutions.len();
    match outcome.stop_reason {
        StopReason::Found => {}
        StopReason::Exhausted => {
            println!("only {found} distinct solutions exist on the universe ({top_k} requested)")
        }
        _ if found > 0 && noise.is_some() && top_k == 1 => {
            println!("stopped by {reason} before the answer's objective was proven least")
        }
        _ if found > 0 && noise.is_some() => {
            println!("stopped by {reason} before the {top_k} least objectives were proven")
        }
        _ if found > 0 => println!("stopped by {reason} before all {top_k} requested solutions were found"),
        _ => {}
    }
    println!(
        "stats: {} infixes, {} languages, {} ms",
        stats.infixes, stats.languages, stats.millis
    );
    if stats.rounds > 0 {
        println!(
            "incremental: {} rounds on a growing subset of the examples, the last on {} of them",
            stats.rounds, stats.examples_searched
        );
    }
    if let Some(t) = &stats.trimmed {
        let found = match t.objective {
            Some(o) => format!("objective {o}"),
            None => "none".to_string(),
        };
        let rounds = counted(u64::from(t.rounds), "round");
        println!(
            "trimming first: {found} ({}, {} ms, {rounds}, {} set aside){}",
            stop_reason_name(t.stop_reason),
            t.millis,
            t.set_aside,
            if t.answer { ", the answer" } else { "" }
        );
    }
    if let Some(first) = &stats.consistent_first {
        let found = match first.cost {
            Some(c) => format!("cost {c}"),
            None => "none".to_string(),
        };
        let rounds = match first.rounds {
            0 => String::new(),
            1 => ", 1 round".to_string(),
            n => format!(", {n} rounds"),
        };
        println!(
            "consistent search first: {found} ({}, {} ms{rounds}){}",
            stop_reason_name(first.stop_reason),
            first.millis,
            if first.answer { ", the answer" } else { "" }
        );
    }
    if let Some(p) = &stats.polished {
        let (moves, starts) = (
            counted(u64::from(p.moves), "edit"),
            counted(u64::from(p.starts), "start"),
        );
        println!(
            "polishing last: objective {} to {} ({starts}, {moves}, {} candidates, {} ms{}){}",
            p.from,
            p.objective,
            p.candidates,
            p.millis,
            if p.local_optimum {
                ", no edit improves them"
            } else {
                ", stopped by its time or candidate limit"
            },
            if p.answer { ", the answer" } else { "" }
        );
    }
    if let (Some(bound), StopReason::Timeout | StopReason::Memory | StopReason::Cancelled) =
        (stats.lower_bound, outcome.stop_reason)
    {
        match outcome.solutions.as_slice() {
            [only] => {
                let o = objective(only, noise).unwrap_or(bound);
                println!(
                    "least objective proven: at least {bound} (the answer's {o}, a gap of {})",
                    o.saturating_sub(bound)
                );
            }
            _ => println!("least objective proven: at least {bound}"),
        }
    }
    if stats.budgeted_attempts > 0 {
        println!(
            "budgeted: {} restarts with a cost budget after the plain search filled its memory, {} vectors pruned",
            stats.budgeted_attempts, stats.pruned
        );
    }
}
