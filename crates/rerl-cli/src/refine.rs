//! `rerl refine`: show the agent's trajectory under the inferred regex, ask whether it does the
//! task, keep the answer in the example file, refit, ask again.

use std::fs;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{bail, Context};
use rerl_envs::{render, GridWorld};
use rerl_lang::{CostModel, Regex};
use rerl_reward::{
    refine, Ask, Demonstrator, Labelled, RefineOptions, RefineStop, RegexDemonstrator, Reply, Rerl,
    RerlConfig, RewardError,
};
use rerl_synth::{parse_examples, Format};

use crate::env::EnvSpec;
use crate::infer::FormatArg;
use crate::input::{self, COST_HELP};

/// Arguments of `rerl refine`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Each round infers the cheapest regex consistent with FILE, shows the trajectory \
    that an agent\nmaximising it takes in the environment (the cheapest feasible trajectory the regex \
    accepts),\nand asks whether it does the task. The answer is added to FILE in its own format (a \
    `+`/`-`\nline, a line at the end of the `++` or `--` section, a JSON line) by writing a temporary \
    file\nand renaming it, so quitting or Ctrl-C loses no earlier answer. Where the regex accepts no\n\
    feasible trajectory, it asks for one that does the task. It stops when the agent's trajectory\n\
    is labelled positive, after --max-queries questions, or at `q`.\n\n\
    Examples:\n  \
    rerl refine demos.txt --world crafting --seed 3\n  \
    rerl refine demos.txt --world collection --seed 1 --oracle '(01(B|C))*'\n\n\
    Exit status: 0 when it stopped (labelled positive, budget, q), 2 for bad input."
)]
pub struct Args {
    /// Example file; the answers are added to it.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// The environment the agent acts in.
    #[command(flatten)]
    pub env: EnvSpec,
    /// Input format (default: detected from the text).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    #[arg(long, default_value = "table4", value_parser = input::cost_model, help = COST_HELP)]
    pub cost: CostModel,
    /// Answer from this regex (the task) instead of asking on the terminal.
    #[arg(long, value_name = "REGEX")]
    pub oracle: Option<String>,
    /// Most questions to ask.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub max_queries: usize,
    /// Wall-clock limit of each fit in seconds (0 for none).
    #[arg(long, default_value_t = 60.0, value_name = "SECS")]
    pub timeout: f64,
}

/// Runs `rerl refine`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    if args.file == Path::new("-") {
        bail!("rerl refine adds the answers to FILE, so it reads a file, not standard input");
    }
    let world = args.env.build()?;
    let alphabet = world.alphabet();
    let text =
        fs::read_to_string(&args.file).with_context(|| format!("cannot read {}", args.file.display()))?;
    let format = match args.format {
        Some(f) => Format::from(f),
        None => Format::detect(&text).with_context(|| {
            format!(
                "{}: cannot tell the format (give --format lines, sections or jsonl)",
                args.file.display()
            )
        })?,
    };
    let examples = parse_examples(&text, Some(format), Some(&alphabet)).with_context(|| {
        format!(
            "{} (the {} world's symbols are {alphabet})",
            args.file.display(),
            world.kind()
        )
    })?;
    let demonstrations: Vec<Labelled> = examples
        .positive()
        .iter()
        .map(|p| Labelled::new(p.clone(), true))
        .chain(
            examples
                .negative()
                .iter()
                .map(|n| Labelled::new(n.clone(), false)),
        )
        .collect();
    let mut config = RerlConfig {
        cost: args.cost,
        alphabet: Some(alphabet.clone()),
        ..RerlConfig::default()
    };
    config.limits.timeout = match args.timeout {
        0.0 => None,
        secs => Some(
            Duration::try_from_secs_f64(secs)
                .with_context(|| format!("--timeout {secs} is not a number of seconds"))?,
        ),
    };
    let mut model = Rerl::new(config);
    let file = ExampleFile {
        path: args.file.clone(),
        format,
    };
    let mut demonstrator: Box<dyn Demonstrator> = match &args.oracle {
        Some(text) => {
            let regex = Regex::parse(text, &alphabet).with_context(|| format!("--oracle {text:?}"))?;
            Box::new(Oracle {
                inner: RegexDemonstrator::new(regex, &alphabet)?,
                file,
            })
        }
        None => Box::new(Person {
            file,
            describe: args.env.describe(&world),
            input: std::io::stdin().lock(),
        }),
    };
    let options = RefineOptions {
        max_queries: args.max_queries,
        show: None,
    };
    let run = refine(
        &mut model,
        &demonstrations,
        std::slice::from_ref(&world),
        demonstrator.as_mut(),
        &options,
    )
    .with_context(|| format!("refining the regex of {}", args.file.display()))?;
    let regex = run
        .end
        .regexes
        .as_ref()
        .and_then(|r| r.first().cloned())
        .unwrap_or_default();
    let why = match run.stop {
        RefineStop::AllPositive => "the agent's trajectory is labelled positive",
        RefineStop::Budget => "--max-queries reached",
        RefineStop::NothingToAsk => "nothing left to ask (no demonstration where the regex accepts nothing)",
        RefineStop::Stopped => "stopped on request",
    };
    println!("regex: {regex}");
    match &run.end.agent[0] {
        Some(t) => println!("agent: {t}"),
        None => println!("agent: nothing feasible is accepted"),
    }
    println!("stopped: {why}; questions asked: {}", run.queries());
    Ok(ExitCode::SUCCESS)
}

/// The example file the answers go to, in its own format.
struct ExampleFile {
    path: PathBuf,
    format: Format,
}

impl ExampleFile {
    /// Adds `trajectory` with `label` to the file: the whole new text goes to a temporary file
    /// beside it, which is then renamed over it, so an interruption leaves the old or the new
    /// file, never half of one.
    fn add(&self, trajectory: &str, label: bool) -> Result<(), RewardError> {
        self.write(trajectory, label)
            .map_err(|e| RewardError::Demonstrator {
                source: format!("{e:#}").into(),
            })
    }

    fn write(&self, trajectory: &str, label: bool) -> anyhow::Result<()> {
        let path = &self.path;
        let text = fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let new = with_example(&text, self.format, trajectory, label);
        let name = path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
        let temp = path.with_file_name(format!(".{name}.rerl-refine.{}", std::process::id()));
        let result = (|| {
            let mut out = fs::File::create(&temp)?;
            out.write_all(new.as_bytes())?;
            out.sync_all()?;
            fs::set_permissions(&temp, fs::metadata(path)?.permissions())?;
            fs::rename(&temp, path)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&temp);
        }
        result.with_context(|| format!("cannot write {}", path.display()))
    }
}

/// `text` with one more example at the end of the right place: a `+`/`-` line or a JSON line at
/// the end, or, in a section file, the last line of the positives (before `--`) or of the
/// negatives (the end). Line endings follow the text's.
fn with_example(text: &str, format: Format, trajectory: &str, label: bool) -> String {
    let newline = if text.contains("\r\n") { "\r\n" } else { "\n" };
    let line = match format {
        Format::Lines => format!("{} {trajectory}", if label { '+' } else { '-' }),
        Format::JsonLines => serde_json::json!({"trajectory": trajectory, "label": label}).to_string(),
        Format::Sections => trajectory.to_string(),
    };
    if format == Format::Sections && label {
        // The positives end at the first `--` line after the `++` line.
        let mut offset = 0;
        let mut seen_plus = false;
        for l in text.split_inclusive('\n') {
            let marker = l.trim();
            if seen_plus && marker == "--" {
                return format!("{}{line}{newline}{}", &text[..offset], &text[offset..]);
            }
            seen_plus |= marker == "++";
            offset += l.len();
        }
    }
    let mut out = text.to_string();
    if !out.is_empty() && !out.ends_with('\n') {
        out.push_str(newline);
    }
    out.push_str(&line);
    out.push_str(newline);
    out
}

/// A person at the terminal: shows the route, reads `y`, `n` or `q`.
struct Person<R> {
    file: ExampleFile,
    describe: String,
    input: R,
}

impl<R: BufRead> Person<R> {
    /// One line of the answer, trimmed; `None` at the end of the input.
    fn read_line(&mut self) -> Result<Option<String>, RewardError> {
        std::io::stdout().flush().map_err(demonstrator_error)?;
        let mut line = String::new();
        let read = self.input.read_line(&mut line).map_err(demonstrator_error)?;
        Ok((read > 0).then(|| line.trim().to_string()))
    }
}

fn demonstrator_error(e: std::io::Error) -> RewardError {
    RewardError::Demonstrator { source: e.into() }
}

fn show_regex(ask: &Ask<'_>) -> String {
    ask.regexes.and_then(|r| r.first()).cloned().unwrap_or_default()
}

impl<R: BufRead> Demonstrator for Person<R> {
    fn label(&mut self, ask: &Ask<'_>, trajectory: &str) -> Result<Reply<bool>, RewardError> {
        let route = ask.world.route(trajectory).map_err(|e| RewardError::Act {
            reason: e.to_string(),
        })?;
        println!();
        println!(
            "{}; regex {} -> {trajectory} in {} steps",
            self.describe,
            show_regex(ask),
            route.steps()
        );
        print!("{}", render::ascii(ask.world.grid(), Some(&route)));
        loop {
            print!("{trajectory}: does this do the task? [y/n/q] ");
            let Some(answer) = self.read_line()? else {
                println!();
                return Ok(Reply::Stop);
            };
            let label = match answer.to_ascii_lowercase().as_str() {
                "y" | "yes" => true,
                "n" | "no" => false,
                "q" | "quit" => return Ok(Reply::Stop),
                _ => {
                    println!("please answer y (it does), n (it does not) or q (quit)");
                    continue;
                }
            };
            self.file.add(trajectory, label)?;
            return Ok(Reply::Answer(label));
        }
    }

    fn demonstrate(&mut self, ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        println!();
        println!(
            "{}; the regex {} accepts no trajectory of this environment",
            self.describe,
            show_regex(ask)
        );
        print!("{}", render::ascii(ask.world.grid(), None));
        loop {
            print!(
                "type a trajectory that does the task (symbols {}), an empty line for none, q to quit: ",
                ask.world.alphabet()
            );
            let Some(answer) = self.read_line()? else {
                println!();
                return Ok(Reply::Stop);
            };
            match answer.as_str() {
                "" => return Ok(Reply::Answer(None)),
                "q" | "Q" => return Ok(Reply::Stop),
                t => match ask.world.tokens(t) {
                    Ok(_) => {
                        self.file.add(t, true)?;
                        return Ok(Reply::Answer(Some(t.to_string())));
                    }
                    Err(e) => println!("not a trajectory of this environment: {e}"),
                },
            }
        }
    }
}

/// `--oracle`: the task's regex answers; each answer is printed and kept in the file.
struct Oracle {
    inner: RegexDemonstrator,
    file: ExampleFile,
}

impl Demonstrator for Oracle {
    fn label(&mut self, ask: &Ask<'_>, trajectory: &str) -> Result<Reply<bool>, RewardError> {
        let reply = self.inner.label(ask, trajectory)?;
        if let Reply::Answer(label) = reply {
            println!(
                "regex {} -> {trajectory}: {}",
                show_regex(ask),
                if label { "yes" } else { "no" }
            );
            self.file.add(trajectory, label)?;
        }
        Ok(reply)
    }

    fn demonstrate(&mut self, ask: &Ask<'_>) -> Result<Reply<Option<String>>, RewardError> {
        let reply = self.inner.demonstrate(ask)?;
        match &reply {
            Reply::Answer(Some(t)) => {
                println!(
                    "regex {} accepts nothing here; demonstration: {t}",
                    show_regex(ask)
                );
                self.file.add(t, true)?;
            }
            Reply::Answer(None) => println!(
                "regex {} accepts nothing here, nor does the oracle",
                show_regex(ask)
            ),
            Reply::Stop => {}
        }
        Ok(reply)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_go_to_the_end_of_the_right_section() {
        let text = "ones\n++\n1\n--\n0\n";
        assert_eq!(
            with_example(text, Format::Sections, "11", true),
            "ones\n++\n1\n11\n--\n0\n"
        );
        assert_eq!(
            with_example(text, Format::Sections, "10", false),
            "ones\n++\n1\n--\n0\n10\n"
        );
        // A `--` in the free text before `++` is not the marker.
        let text = "a -- b\n--\n++\n1\n--\n";
        assert_eq!(
            with_example(text, Format::Sections, "11", true),
            "a -- b\n--\n++\n1\n11\n--\n"
        );
        assert_eq!(with_example("+ 1", Format::Lines, "0", false), "+ 1\n- 0\n");
        assert_eq!(
            with_example("+ 1\r\n", Format::Lines, "11", true),
            "+ 1\r\n+ 11\r\n"
        );
        assert_eq!(
            with_example("", Format::JsonLines, "WI", true),
            "{\"label\":true,\"trajectory\":\"WI\"}\n"
        );
    }

    #[test]
    fn each_format_reads_back_what_was_added() {
        let texts = [
            (Format::Lines, "+ WISG\n- WIG\n"),
            (Format::Sections, "pickaxe\n++\nWISG\n--\nWIG\n"),
            (
                Format::JsonLines,
                "{\"trajectory\": \"WISG\", \"label\": true}\n{\"trajectory\": \"WIG\", \"label\": false}\n",
            ),
        ];
        for (format, text) in texts {
            let more = with_example(&with_example(text, format, "IWSG", true), format, "S", false);
            let examples = parse_examples(&more, Some(format), None).unwrap();
            assert_eq!(examples.positive(), ["WISG", "IWSG"], "{format}");
            assert_eq!(examples.negative(), ["WIG", "S"], "{format}");
        }
    }
}
