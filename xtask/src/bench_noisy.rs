//! `cargo xtask bench noisy`: noise-tolerant synthesis on seeded generated problems (issue 20).
//!
//! A spec file (TOML, every parameter of the generator; `docs/bench/noisy.toml` is the issue's
//! grid, `docs/bench/noisy-small.toml` the small one measured in docs/BENCHMARKS.md) lists the
//! demonstration counts, length caps, noise levels and replicates. Each replicate of a (count,
//! length cap) cell draws an intent of the paper's kind (a concatenation of symbols, unions of
//! symbols and short sequences, some starred, as `(W|I)G*(W|S)` or `(0|1)*C(10B)*`) over 4-6
//! symbols, and demonstrations from it: positives the intent accepts, negatives it rejects
//! (near misses, one edit from a positive, and random strings). The same demonstrations are
//! then searched at every noise level, with the labels of the first `round(noise · n)` of one
//! seeded permutation of them flipped (so the 10% flips include the 5% ones). Every problem is
//! searched with `cost + λ · errors` (errors counted per demonstration) under its own time
//! and memory limits, in a child process of its own (this binary with `--one`), so that its
//! peak memory (`VmHWM`) is its own.
//!
//! Columns: time, peak memory, rounds (`Stats::rounds`), proven (the search ended `found` or
//! `exhausted`, so its objective is the least), and whether the answer's objective matched or
//! beat the intent's own on the noisy labels (it must when proven; a search a limit stopped
//! may still have matched it).

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use anyhow::{bail, ensure, Context};
use indicatif::{ProgressBar, ProgressStyle};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::{Alphabet, CostModel, Dfa, Regex};
use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};

use crate::process::repo_root;

/// Options.
#[derive(clap::Args)]
pub struct Args {
    /// The generator and limits (see docs/bench/noisy.toml for every key).
    #[arg(long, default_value = "docs/bench/noisy.toml")]
    spec: PathBuf,
    /// Also write the rows as a JSON array to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Print only the problems, without searching (intents, sizes, flips).
    #[arg(long)]
    dry_run: bool,
    /// Print the table of rows saved by `--json` instead of searching.
    #[arg(long, value_name = "ROWS")]
    redraw: Option<PathBuf>,
    /// Write each problem's demonstrations to DIR/<name>.txt (`rerl infer`'s `+ s` / `- s`
    /// lines, its intent and flips in a comment) instead of searching, e.g. for
    /// `rerl infer --noise 200 --cost table4 --alphabet <symbols> DIR/<name>.txt`.
    #[arg(long, value_name = "DIR")]
    write: Option<PathBuf>,
    /// Internal: search problem number N of the spec and print its row as JSON.
    #[arg(long, hide = true, value_name = "N")]
    one: Option<usize>,
}

/// The generator and the limits: every parameter of the benchmark.
#[derive(Debug, Clone, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Seed of everything random.
    pub seed: u64,
    /// Problems per (demonstrations, length cap) cell; each is searched at every noise level.
    pub replicates: usize,
    /// Demonstrations per problem (positives and negatives together).
    pub demonstrations: Vec<usize>,
    /// Length caps: a problem's demonstrations have lengths in `min_length..=cap`.
    pub max_lengths: Vec<usize>,
    /// Least demonstration length.
    pub min_length: usize,
    /// Label noise levels: the share of demonstrations whose label is flipped.
    pub noise: Vec<f64>,
    /// Share of positives among the demonstrations (before the flips).
    pub positive_share: f64,
    /// Share of the negatives made by one edit of a positive (the rest are random strings);
    /// either kind is redrawn until the intent rejects it.
    pub near_miss_share: f64,
    /// Alphabet sizes, inclusive range `[least, most]`; the symbols are the first of `ABCDEF`.
    pub symbols: [usize; 2],
    /// Parts the intent concatenates, inclusive range.
    pub parts: [usize; 2],
    /// Chance that a part is starred (at least one is, so that long strings exist).
    pub star_share: f64,
    /// Chance that a part's body is a union of 2 or 3 symbols.
    pub union_share: f64,
    /// Chance that a part's body is a sequence of two symbols (else a single symbol).
    pub sequence_share: f64,
    /// Cost model (`table4`, `table2`, `uniform` or the textual form).
    pub cost: String,
    /// Penalty per misclassified demonstration.
    pub lambda: u32,
    /// Wall-clock limit per problem, seconds.
    pub timeout_s: f64,
    /// Memory limit per problem, MiB (the search's own accounting, as `rerl infer --max-memory`).
    pub max_memory_mib: usize,
}

/// One problem: an intent and its (noisy) demonstrations.
struct Problem {
    name: String,
    demonstrations: usize,
    max_length: usize,
    noise: f64,
    replicate: usize,
    alphabet: Alphabet,
    intent: Regex,
    positive: Vec<String>,
    negative: Vec<String>,
    flipped: usize,
}

/// One row of the table.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct Row {
    name: String,
    demonstrations: usize,
    max_length: usize,
    noise: f64,
    replicate: usize,
    symbols: usize,
    intent: String,
    /// Labels flipped.
    flipped: usize,
    infixes: usize,
    /// The intent's cost, errors on the noisy labels, and objective `cost + λ · errors`.
    intent_cost: u32,
    intent_errors: usize,
    intent_objective: u64,
    regex: Option<String>,
    cost: Option<u32>,
    errors: Option<usize>,
    objective: Option<u64>,
    stop_reason: StopReason,
    /// The search ended `found` or `exhausted`: its objective is the least.
    proven: bool,
    /// The answer's objective is at most the intent's.
    matched_or_beaten: bool,
    /// Highest cost level the search completed (every regex up to it was considered).
    max_level: u32,
    rounds: u32,
    /// The least objective the search proved (equal to `objective` when proven).
    #[serde(default)]
    lower_bound: Option<u64>,
    /// The cost of the consistent regex the search found first, if any, and whether it is
    /// the answer (`rerl_synth::Stats::consistent_first`).
    #[serde(default)]
    consistent_cost: Option<u32>,
    #[serde(default)]
    consistent_answer: bool,
    /// Trimming (`rerl_synth::Stats::trimmed`): the least objective among its regexes, its
    /// rounds, the strings it set aside, its milliseconds, and whether its regex is the answer
    /// (absent in rows measured before it existed).
    #[serde(default)]
    trim_objective: Option<u64>,
    #[serde(default)]
    trim_rounds: u32,
    #[serde(default)]
    trim_set_aside: usize,
    #[serde(default)]
    trim_millis: u64,
    #[serde(default)]
    trim_answer: bool,
    /// Polishing: the objective it started from and reached, its edits and time, and whether
    /// its regex is the answer (absent in rows measured before it existed).
    #[serde(default)]
    polish_from: Option<u64>,
    #[serde(default)]
    polish_objective: Option<u64>,
    #[serde(default)]
    polish_moves: u32,
    #[serde(default)]
    polish_millis: u64,
    #[serde(default)]
    polish_answer: bool,
    languages: usize,
    millis: u64,
    /// Peak resident memory of the child process, MiB (absent where `/proc` is missing).
    peak_mib: Option<f64>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let spec_path = if args.spec.is_absolute() {
        args.spec.clone()
    } else {
        repo_root().join(&args.spec)
    };
    let text =
        std::fs::read_to_string(&spec_path).with_context(|| format!("reading {}", spec_path.display()))?;
    let spec: Spec = toml::from_str(&text).with_context(|| format!("parsing {}", spec_path.display()))?;
    check(&spec).with_context(|| spec_path.display().to_string())?;
    let cost = CostModel::parse(&spec.cost).context("cost")?;
    let problems = generate(&spec)?;
    if let Some(n) = args.one {
        let problem = problems
            .get(n)
            .with_context(|| format!("problem {n}: the spec has {}", problems.len()))?;
        println!("{}", serde_json::to_string(&solve(problem, &spec, cost)?)?);
        return Ok(());
    }
    println!(
        "spec {}: {} problems; cost {cost}, λ {}, limits {} s and {} MiB per problem, one thread",
        spec_path.display(),
        problems.len(),
        spec.lambda,
        spec.timeout_s,
        spec.max_memory_mib
    );
    if let Some(path) = &args.redraw {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let rows: Vec<Row> =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        print!("{}", table(&spec, &rows));
        return Ok(());
    }
    if let Some(dir) = &args.write {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for p in &problems {
            let path = dir.join(format!("{}.txt", p.name));
            std::fs::write(&path, problem_text(p, &spec))
                .with_context(|| format!("writing {}", path.display()))?;
        }
        println!("wrote {} problems to {}", problems.len(), dir.display());
        return Ok(());
    }
    if args.dry_run {
        for p in &problems {
            println!(
                "{:<22} {} symbols  {:<28} {:>3}+ {:>3}-  {} flipped",
                p.name,
                p.alphabet.len(),
                p.intent.to_string(),
                p.positive.len(),
                p.negative.len(),
                p.flipped
            );
        }
        return Ok(());
    }
    let exe = std::env::current_exe()?;
    let bar = ProgressBar::new(problems.len() as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "bench noisy [{elapsed_precise}] {wide_bar} {pos}/{len} (ETA {eta}) {msg}",
    ) {
        bar.set_style(style);
    }
    // Rows go to stdout above the bar (which draws on stderr, and only on a terminal).
    let say = |line: String| bar.suspend(|| println!("{line}"));
    say(format!(
        "{:<22} {:>7} {:>8} {:>9} {:>6} {:>6} {:>8}  {:<24} regex",
        "problem", "infixes", "ms", "peak MiB", "proven", "match", "obj", "intent (obj)"
    ));
    let mut rows = Vec::new();
    for (n, p) in problems.iter().enumerate() {
        bar.set_message(p.name.clone());
        let out = Command::new(&exe)
            .args(["bench", "noisy", "--spec"])
            .arg(&spec_path)
            .args(["--one", &n.to_string()])
            .stderr(std::process::Stdio::inherit())
            .output()
            .with_context(|| format!("running the child for {}", p.name))?;
        if !out.status.success() {
            bail!(
                "child for {} failed: {}",
                p.name,
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let row: Row = serde_json::from_slice(&out.stdout).context("child row")?;
        say(format!(
            "{:<22} {:>7} {:>8} {:>9} {:>6} {:>6} {:>8}  {:<24} {}",
            row.name,
            row.infixes,
            row.millis,
            row.peak_mib.map_or("-".into(), |m| format!("{m:.1}")),
            if row.proven { "yes" } else { "no" },
            if row.matched_or_beaten { "yes" } else { "no" },
            row.objective.map_or("-".into(), |o| o.to_string()),
            format!("{} ({})", row.intent, row.intent_objective),
            row.regex
                .clone()
                .unwrap_or_else(|| format!("({:?})", row.stop_reason))
        ));
        rows.push(row);
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!();
    print!("{}", table(&spec, &rows));
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// A problem as `rerl infer` reads it: `+ s` / `- s` lines (a demonstration per line, with
/// its multiplicity), after comment lines that say where it comes from.
fn problem_text(p: &Problem, spec: &Spec) -> String {
    let symbols: String = p.alphabet.symbols().iter().collect();
    let mut text = format!(
        "# {}: intent {}, {} flipped of {} demonstrations (noise {}), seed {}\n\
         # rerl infer --noise {} --cost {} --alphabet {symbols} {}.txt\n",
        p.name, p.intent, p.flipped, p.demonstrations, p.noise, spec.seed, spec.lambda, spec.cost, p.name
    );
    for (sign, strings) in [('+', &p.positive), ('-', &p.negative)] {
        for s in strings {
            text.push(sign);
            if !s.is_empty() {
                text.push(' ');
                text.push_str(s);
            }
            text.push('\n');
        }
    }
    text
}

/// Rejects a spec the generator cannot follow, naming the key.
fn check(spec: &Spec) -> anyhow::Result<()> {
    let share = |x: f64, key: &str| {
        ensure!((0.0..=1.0).contains(&x), "{key} = {x}: a share lies in [0, 1]");
        Ok(())
    };
    share(spec.positive_share, "positive_share")?;
    share(spec.near_miss_share, "near_miss_share")?;
    share(spec.star_share, "star_share")?;
    share(spec.union_share, "union_share")?;
    share(spec.sequence_share, "sequence_share")?;
    ensure!(
        spec.union_share + spec.sequence_share <= 1.0,
        "union_share + sequence_share = {} is over 1",
        spec.union_share + spec.sequence_share
    );
    for &x in &spec.noise {
        share(x, "noise")?;
    }
    ensure!(
        (2..=6).contains(&spec.symbols[0]) && spec.symbols[0] <= spec.symbols[1] && spec.symbols[1] <= 6,
        "symbols = {:?}: a range within [2, 6]",
        spec.symbols
    );
    ensure!(
        1 <= spec.parts[0] && spec.parts[0] <= spec.parts[1],
        "parts = {:?}: a range [least, most] with least >= 1",
        spec.parts
    );
    ensure!(
        spec.max_lengths.iter().all(|&m| m >= spec.min_length),
        "max_lengths {:?}: each at least min_length {}",
        spec.max_lengths,
        spec.min_length
    );
    ensure!(
        spec.demonstrations.iter().all(|&d| d >= 2),
        "demonstrations {:?}: each at least 2",
        spec.demonstrations
    );
    ensure!(
        spec.timeout_s > 0.0 && spec.timeout_s.is_finite(),
        "timeout_s = {}: a positive number of seconds",
        spec.timeout_s
    );
    ensure!(spec.max_memory_mib > 0, "max_memory_mib: at least 1");
    Ok(())
}

/// Every problem of the spec, in the order the table lists them.
fn generate(spec: &Spec) -> anyhow::Result<Vec<Problem>> {
    let mut out = Vec::new();
    for (i, &n) in spec.demonstrations.iter().enumerate() {
        for (j, &max_length) in spec.max_lengths.iter().enumerate() {
            for r in 0..spec.replicates {
                // One stream per (count, cap, replicate), shared by the noise levels.
                let stream = ((i as u64) << 40) | ((j as u64) << 20) | r as u64;
                let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
                rng.set_stream(stream);
                let (alphabet, intent, dfa) = draw_intent(spec, max_length, &mut rng)?;
                let n_pos = ((n as f64 * spec.positive_share).round() as usize).min(n);
                let mut labelled: Vec<(String, bool)> = Vec::with_capacity(n);
                for _ in 0..n_pos {
                    labelled.push((accepted(&dfa, spec.min_length, max_length, &mut rng)?, true));
                }
                for _ in n_pos..n {
                    labelled.push((rejected(&dfa, spec, max_length, &mut rng)?, false));
                }
                let mut order: Vec<usize> = (0..n).collect();
                order.shuffle(&mut rng);
                for &noise in &spec.noise {
                    let flipped = (noise * n as f64).round() as usize;
                    let mut labels: Vec<bool> = labelled.iter().map(|(_, l)| *l).collect();
                    for &k in &order[..flipped] {
                        labels[k] = !labels[k];
                    }
                    let pick = |want: bool| -> Vec<String> {
                        labelled
                            .iter()
                            .zip(&labels)
                            .filter(|(_, &l)| l == want)
                            .map(|((s, _), _)| s.clone())
                            .collect()
                    };
                    out.push(Problem {
                        name: format!("d{n}_l{max_length}_n{:02}_r{r}", (noise * 100.0).round() as u32),
                        demonstrations: n,
                        max_length,
                        noise,
                        replicate: r,
                        alphabet: alphabet.clone(),
                        intent: intent.clone(),
                        positive: pick(true),
                        negative: pick(false),
                        flipped,
                    });
                }
            }
        }
    }
    Ok(out)
}

/// An intent over a drawn alphabet that accepts strings of some length in
/// `min_length..=max_length` and rejects some too; redrawn until it does.
fn draw_intent(
    spec: &Spec,
    max_length: usize,
    rng: &mut ChaCha8Rng,
) -> anyhow::Result<(Alphabet, Regex, Dfa)> {
    let k = rng.random_range(spec.symbols[0]..=spec.symbols[1]);
    let alphabet = Alphabet::new(&"ABCDEF"[..k])?;
    let symbols = alphabet.symbols().to_vec();
    for _ in 0..1000 {
        let parts = rng.random_range(spec.parts[0]..=spec.parts[1]);
        let starred = rng.random_range(0..parts);
        let mut out = Vec::with_capacity(parts);
        for p in 0..parts {
            let x: f64 = rng.random();
            let body = if x < spec.union_share {
                let m = rng.random_range(2..=3.min(k));
                let chosen: Vec<Regex> = symbols.choose_multiple(rng, m).map(|&c| Regex::sym(c)).collect();
                Regex::union(chosen)
            } else if x < spec.union_share + spec.sequence_share {
                Regex::concat(vec![
                    Regex::sym(*symbols.choose(rng).expect("symbols")),
                    Regex::sym(*symbols.choose(rng).expect("symbols")),
                ])
            } else {
                Regex::sym(*symbols.choose(rng).expect("symbols"))
            };
            out.push(if p == starred || rng.random_bool(spec.star_share) {
                Regex::star(body)
            } else {
                body
            });
        }
        let intent = Regex::concat(out).flatten();
        let dfa = intent.compile(&alphabet)?;
        let long = reach(&dfa, max_length);
        let has_long = (spec.min_length..=max_length).any(|l| long[l][dfa.start()]);
        let everything = Regex::star(Regex::union(symbols.iter().map(|&c| Regex::sym(c)).collect()));
        if has_long && !intent.equivalent(&everything, &alphabet)? {
            return Ok((alphabet, intent, dfa));
        }
    }
    bail!(
        "no intent over {k} symbols accepts a string of length {}..={max_length} in 1000 draws",
        spec.min_length
    )
}

/// `reach[r][q]`: some string of exactly `r` symbols leads from state `q` to acceptance.
fn reach(dfa: &Dfa, max: usize) -> Vec<Vec<bool>> {
    let (n, k) = (dfa.num_states(), dfa.alphabet().len());
    let mut out = vec![(0..n).map(|q| dfa.is_accepting(q)).collect::<Vec<bool>>()];
    for r in 1..=max {
        let prev = &out[r - 1];
        let row = (0..n)
            .map(|q| (0..k).any(|i| prev[dfa.next_index(q, i)]))
            .collect();
        out.push(row);
    }
    out
}

/// A string the intent accepts, of a uniformly drawn feasible length, each symbol drawn
/// uniformly among those that keep acceptance reachable in the length left.
fn accepted(dfa: &Dfa, min: usize, max: usize, rng: &mut ChaCha8Rng) -> anyhow::Result<String> {
    let table = reach(dfa, max);
    let lengths: Vec<usize> = (min..=max).filter(|&l| table[l][dfa.start()]).collect();
    let &len = lengths
        .choose(rng)
        .context("the intent accepts no string of these lengths")?;
    let symbols = dfa.alphabet().symbols();
    let (mut q, mut s) = (dfa.start(), String::with_capacity(len));
    for left in (0..len).rev() {
        let ok: Vec<usize> = (0..symbols.len())
            .filter(|&i| table[left][dfa.next_index(q, i)])
            .collect();
        let &i = ok.choose(rng).expect("a reachable state has a way on");
        s.push(symbols[i]);
        q = dfa.next_index(q, i);
    }
    Ok(s)
}

/// A string the intent rejects: with chance `near_miss_share` one edit (substitution,
/// insertion, deletion) of an accepted string, else a uniform random string; lengths stay in
/// `min_length..=max_length`.
fn rejected(dfa: &Dfa, spec: &Spec, max: usize, rng: &mut ChaCha8Rng) -> anyhow::Result<String> {
    let symbols = dfa.alphabet().symbols();
    let min = spec.min_length;
    for _ in 0..10_000 {
        let s: Vec<char> = if rng.random_bool(spec.near_miss_share) {
            let mut s: Vec<char> = accepted(dfa, min, max, rng)?.chars().collect();
            let at = rng.random_range(0..=s.len());
            match rng.random_range(0..3) {
                0 if at < s.len() => s[at] = *symbols.choose(rng).expect("symbols"),
                1 if s.len() < max => s.insert(at, *symbols.choose(rng).expect("symbols")),
                2 if at < s.len() && s.len() > min => {
                    s.remove(at);
                }
                _ => continue,
            }
            s
        } else {
            let len = rng.random_range(min..=max);
            (0..len).map(|_| *symbols.choose(rng).expect("symbols")).collect()
        };
        let s: String = s.into_iter().collect();
        if !dfa.is_match(&s) {
            return Ok(s);
        }
    }
    bail!("no rejected string of length {min}..={max} in 10,000 draws")
}

/// Searches one problem.
fn solve(p: &Problem, spec: &Spec, cost: CostModel) -> anyhow::Result<Row> {
    let examples = Examples::with_multiplicity(p.alphabet.clone(), p.positive.clone(), p.negative.clone())?;
    let lambda = u64::from(spec.lambda);
    let intent_cost = cost.cost(&p.intent);
    let intent_errors = examples.misclassified(&p.intent)?.len();
    let intent_objective = u64::from(intent_cost) + lambda * intent_errors as u64;
    let mut options = SynthOptions::new(cost);
    options.noise_lambda = Some(spec.lambda);
    options.threads = Some(1);
    options.limits.timeout = Some(Duration::from_secs_f64(spec.timeout_s));
    options.limits.max_bytes = Some(spec.max_memory_mib << 20);
    let out = synthesize(&examples, &options)?;
    let best = out.solutions.first();
    let objective = best.map(|s| s.objective(spec.lambda));
    let proven = matches!(out.stop_reason, StopReason::Found | StopReason::Exhausted) && best.is_some();
    Ok(Row {
        name: p.name.clone(),
        demonstrations: p.demonstrations,
        max_length: p.max_length,
        noise: p.noise,
        replicate: p.replicate,
        symbols: p.alphabet.len(),
        intent: p.intent.to_string(),
        flipped: p.flipped,
        infixes: out.stats.infixes,
        intent_cost,
        intent_errors,
        intent_objective,
        regex: best.map(|s| s.regex.to_string()),
        cost: best.map(|s| s.cost),
        errors: best.map(|s| s.errors),
        objective,
        stop_reason: out.stop_reason,
        proven,
        matched_or_beaten: objective.is_some_and(|o| o <= intent_objective),
        max_level: out.stats.max_level,
        rounds: out.stats.rounds,
        lower_bound: out.stats.lower_bound,
        // The least consistent regex, found by the consistent search or proven by trimming.
        consistent_cost: (out.stats.consistent_first.and_then(|c| c.cost))
            .or(out.stats.trimmed.and_then(|t| t.consistent_cost)),
        consistent_answer: out.stats.consistent_first.is_some_and(|c| c.answer)
            || out
                .stats
                .trimmed
                .is_some_and(|t| t.answer && t.consistent_cost.is_some()),
        trim_objective: out.stats.trimmed.and_then(|t| t.objective),
        trim_rounds: out.stats.trimmed.map_or(0, |t| t.rounds),
        trim_set_aside: out.stats.trimmed.map_or(0, |t| t.set_aside),
        trim_millis: out.stats.trimmed.map_or(0, |t| t.millis),
        trim_answer: out.stats.trimmed.is_some_and(|t| t.answer),
        polish_from: out.stats.polished.map(|p| p.from),
        polish_objective: out.stats.polished.map(|p| p.objective),
        polish_moves: out.stats.polished.map_or(0, |p| p.moves),
        polish_millis: out.stats.polished.map_or(0, |p| p.millis),
        polish_answer: out.stats.polished.is_some_and(|p| p.answer),
        languages: out.stats.languages,
        millis: out.stats.millis,
        peak_mib: peak_mib(),
    })
}

/// A Markdown table, one line per (demonstrations, length cap, noise) cell over its replicates.
fn table(spec: &Spec, rows: &[Row]) -> String {
    let mut out = String::from(
        "| demos | length | noise | proven | matched or beaten | consistent found (answer) | trimming's answer | polished answer | largest gap | min ms | max ms | max peak MiB | rounds | stop reasons |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for &n in &spec.demonstrations {
        for &l in &spec.max_lengths {
            for &noise in &spec.noise {
                let cell: Vec<&Row> = rows
                    .iter()
                    .filter(|r| r.demonstrations == n && r.max_length == l && r.noise == noise)
                    .collect();
                if cell.is_empty() {
                    continue;
                }
                let mut ms: Vec<u64> = cell.iter().map(|r| r.millis).collect();
                ms.sort_unstable();
                let peak = cell.iter().filter_map(|r| r.peak_mib).fold(0.0, f64::max);
                let rounds = cell.iter().map(|r| r.rounds).max().unwrap_or(0);
                let mut reasons: Vec<String> = Vec::new();
                for r in &cell {
                    let name = serde_json::to_value(r.stop_reason)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default();
                    if !reasons.contains(&name) {
                        reasons.push(name);
                    }
                }
                let count = |f: fn(&Row) -> bool| cell.iter().filter(|r| f(r)).count();
                // How far the answer's objective is above the least objective proven (0 where
                // proven; `-` where rows have no bound).
                let gap = cell
                    .iter()
                    .filter_map(|r| Some(r.objective?.saturating_sub(r.lower_bound?)))
                    .max()
                    .map_or("-".to_string(), |g| g.to_string());
                out.push_str(&format!(
                    "| {n} | {}-{l} | {:.0}% | {}/{} | {}/{} | {} ({}) | {} | {} | {gap} | {} | {} | {peak:.0} | {rounds} | {} |\n",
                    spec.min_length,
                    noise * 100.0,
                    count(|r| r.proven),
                    cell.len(),
                    count(|r| r.matched_or_beaten),
                    cell.len(),
                    count(|r| r.consistent_cost.is_some()),
                    count(|r| r.consistent_answer),
                    count(|r| r.trim_answer),
                    count(|r| r.polish_answer),
                    ms[0],
                    ms[ms.len() - 1],
                    reasons.join(", ")
                ));
            }
        }
    }
    let proven = rows.iter().filter(|r| r.proven).count();
    let matched = rows.iter().filter(|r| r.matched_or_beaten).count();
    let total: u64 = rows.iter().map(|r| r.millis).sum();
    out.push_str(&format!(
        "\n{proven}/{} proven, {matched}/{} matched or beat the intent's objective; {:.1} s of search in all.\n",
        rows.len(),
        rows.len(),
        total as f64 / 1000.0
    ));
    out
}

/// `VmHWM` of this process in MiB, where `/proc` has it.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Spec {
        let text = std::fs::read_to_string(repo_root().join("docs/bench/noisy-small.toml")).unwrap();
        toml::from_str(&text).unwrap()
    }

    /// `--write`'s text reads back as the same demonstrations, with their multiplicity, so
    /// `rerl infer --noise` searches the problem the bench searched.
    #[test]
    fn written_problems_read_back_as_the_same_demonstrations() {
        let s = spec();
        for p in generate(&s).unwrap().iter().filter(|p| p.flipped > 0).take(3) {
            let text = problem_text(p, &s);
            let demos = rerl_synth::parse_demonstrations(&text, None, Some(&p.alphabet)).unwrap();
            assert_eq!(demos.examples.positive(), &p.positive[..], "{}", p.name);
            assert_eq!(demos.examples.negative(), &p.negative[..], "{}", p.name);
            assert!(text.starts_with(&format!("# {}: intent {}", p.name, p.intent)));
        }
    }

    /// The generator is seeded, labels flip as the noise level says, and the clean labels are
    /// the intent's.
    #[test]
    fn problems_are_seeded_and_flip_what_they_say() {
        let s = spec();
        let (a, b) = (generate(&s).unwrap(), generate(&s).unwrap());
        assert_eq!(
            a.len(),
            s.demonstrations.len() * s.max_lengths.len() * s.replicates * s.noise.len()
        );
        for (p, q) in a.iter().zip(&b) {
            assert_eq!(
                (&p.positive, &p.negative, &p.intent),
                (&q.positive, &q.negative, &q.intent)
            );
            let ex = Examples::with_multiplicity(p.alphabet.clone(), p.positive.clone(), p.negative.clone())
                .unwrap();
            assert_eq!(
                ex.misclassified(&p.intent).unwrap().len(),
                p.flipped,
                "{}",
                p.name
            );
            assert_eq!(p.flipped, (p.noise * p.demonstrations as f64).round() as usize);
            assert_eq!(p.positive.len() + p.negative.len(), p.demonstrations);
            for x in p.positive.iter().chain(&p.negative) {
                assert!(
                    (s.min_length..=p.max_length).contains(&x.len()),
                    "{}: {x}",
                    p.name
                );
            }
            assert!((s.symbols[0]..=s.symbols[1]).contains(&p.alphabet.len()));
        }
    }

    #[test]
    fn a_bad_share_is_named() {
        let mut s = spec();
        s.noise.push(1.5);
        let e = check(&s).unwrap_err().to_string();
        assert!(e.contains("noise") && e.contains("1.5"), "{e}");
    }
}
