//! `rerl match`: accept or reject strings with a regex.

use std::process::ExitCode;

use anyhow::Context;
use rerl_lang::{Alphabet, Regex};

use crate::input;

/// Arguments of `rerl match`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Matching is anchored: a string is accepted when the whole string is in the \
    regex's language.\n\n\
    Examples:\n  \
    rerl match '(0|1)*1' 01 10 ''\n  \
    rerl match --alphabet WISG --json 'ISW*S' ISWS ISS WW"
)]
pub struct Args {
    /// The regex, in the paper's notation: `|` (or `+`) union, postfix `*` and `?`, `ε`, `∅`.
    pub regex: String,
    /// Strings to test (`''` is the empty string).
    #[arg(value_name = "STRING")]
    pub strings: Vec<String>,
    /// Task symbols (default: those of the regex and the strings).
    #[arg(long, value_parser = input::alphabet, value_name = "SYMBOLS")]
    pub alphabet: Option<Alphabet>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `rerl match`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (regex, alphabet) = match &args.alphabet {
        Some(a) => {
            let regex = Regex::parse(&args.regex, a).with_context(|| format!("regex {:?}", args.regex))?;
            for s in &args.strings {
                a.check(s).with_context(|| format!("string {s:?}"))?;
            }
            (regex, a.clone())
        }
        None => {
            let regex = Regex::parse_any(&args.regex).with_context(|| format!("regex {:?}", args.regex))?;
            let mut seen: Vec<String> = args.strings.clone();
            seen.push(regex.symbols().into_iter().collect());
            let alphabet = Alphabet::from_examples(&seen).context("the strings")?;
            (regex, alphabet)
        }
    };
    let dfa = regex
        .compile(&alphabet)
        .with_context(|| format!("compiling {regex}"))?;
    let verdicts: Vec<bool> = args.strings.iter().map(|s| dfa.is_match(s)).collect();
    if args.json {
        let results: Vec<_> = args
            .strings
            .iter()
            .zip(&verdicts)
            .map(|(s, &accepted)| serde_json::json!({"string": s, "accepted": accepted}))
            .collect();
        println!(
            "{}",
            serde_json::json!({"regex": regex.to_string(), "results": results})
        );
    } else {
        for (s, &accepted) in args.strings.iter().zip(&verdicts) {
            let verdict = if accepted { "accept" } else { "reject" };
            let shown = if s.is_empty() { "\"\"" } else { s.as_str() };
            println!("{verdict} {shown}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
