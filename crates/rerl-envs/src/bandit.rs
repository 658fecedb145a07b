//! The contextual bandit of appendix A: k arms, each rewarding the binary contexts that match
//! its hidden regular expression (one of the 12 of Table 1).
//!
//! The context set is the union of the chosen arms' example strings. By default the examples are
//! generated: for each arm, Table 1's number of positives and negatives, drawn uniformly without
//! replacement from the binary strings of length at most [`MAX_GENERATED_LEN`] that the arm's
//! regex accepts and rejects. [`Bandit::from_example_dir`] reads the original problem files
//! instead. A game lasts [`Bandit::horizon`] = 100 k rounds; each round a context is drawn
//! uniformly from the set, and the regret of a pull is the best arm's reward minus the pulled
//! arm's ([`RegretCurve`]).
//!
//! ```
//! use rand::SeedableRng;
//! use rerl_envs::bandit::{Bandit, ARMS};
//! let bandit = Bandit::new(&ARMS[..3], 7)?;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let context = bandit.context(&mut rng);
//! assert!(bandit.best_reward(&context) >= bandit.reward(0, &context));
//! assert_eq!(bandit.horizon(), 300);
//! # Ok::<(), rerl_envs::EnvError>(())
//! ```

use std::path::Path;

use rand::seq::{IndexedRandom, SliceRandom};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rerl_lang::{strings_up_to, Alphabet, Dfa, Regex};

use crate::EnvError;

/// One arm's hidden regex, as printed in Table 1, with its problem's example counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmSpec {
    /// `b1` .. `b12`.
    pub id: &'static str,
    /// The regex over `0 1` (union written `|`).
    pub regex: &'static str,
    /// What it means.
    pub description: &'static str,
    /// Positive examples in the problem file.
    pub positives: usize,
    /// Negative examples in the problem file.
    pub negatives: usize,
    /// The AlphaRegex problem it comes from (`no18`: file `no18_*.txt`).
    pub problem: &'static str,
}

const fn arm(
    id: &'static str,
    regex: &'static str,
    description: &'static str,
    positives: usize,
    negatives: usize,
    problem: &'static str,
) -> ArmSpec {
    ArmSpec {
        id,
        regex,
        description,
        positives,
        negatives,
        problem,
    }
}

/// The 12 arms of Table 1 (operators restored as in NOTES.md section 1).
#[rustfmt::skip]
pub const ARMS: [ArmSpec; 12] = [
    arm("b1",  "0?(1(10)?)*",      "at least two 1s between any two 0s",      7, 7, "no18"),
    arm("b2",  "1?(01)*0?",        "0 and 1 alternate",                       9, 8, "no10"),
    arm("b3",  "000*0(11)*",       "0^n 1^m, n >= 3, m even",                 6, 5, "no12"),
    arm("b4",  "(1?0)*1?1?(01?)*", "at most one pair of consecutive 1s",      5, 5, "no25"),
    arm("b5",  "0?((01)?10?)*",    "every 00 before any 11",                  9, 9, "no24"),
    arm("b6",  "(1|01*01*0)*",     "number of 0s divisible by 3",             8, 7, "no7"),
    arm("b7",  "(1|01*0)*",        "even number of 0s",                       7, 7, "no8"),
    arm("b8",  "1*0?1*0?1*",       "at most two 0s",                          8, 7, "no13"),
    arm("b9",  "(0?1)*",           "each 0 followed by at least one 1",       7, 6, "no11"),
    arm("b10", "(1|011*01)*",      "even number of 0s, each followed by a 1", 6, 9, "no23"),
    arm("b11", "0*(01?|100*)",     "at least one 0 and at most one 1",        6, 9, "no17"),
    arm("b12", "(0?1)*00(10?)*",   "exactly one pair of consecutive 0s",      4, 4, "no21"),
];

/// Generated contexts are binary strings of at most this length (the empty string included).
pub const MAX_GENERATED_LEN: usize = 7;

/// Rounds per arm: a game with k arms lasts `ROUNDS_PER_ARM * k` rounds.
pub const ROUNDS_PER_ARM: usize = 100;

/// The arm of Table 1 with id `id` (`b1` .. `b12`).
pub fn arm_by_id(id: &str) -> Result<ArmSpec, EnvError> {
    ARMS.iter()
        .copied()
        .find(|a| a.id == id)
        .ok_or_else(|| EnvError::UnknownArm {
            id: id.to_string(),
            known: ARMS.iter().map(|a| a.id).collect::<Vec<_>>().join(", "),
        })
}

/// `k` distinct arms of Table 1 drawn uniformly (the paper draws k of the 12 per run), in draw
/// order; `k` is capped at 12.
pub fn sample_arms(k: usize, rng: &mut dyn RngCore) -> Vec<ArmSpec> {
    let mut arms = ARMS.to_vec();
    arms.shuffle(rng);
    arms.truncate(k);
    arms
}

/// One arm's examples.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ArmExamples {
    /// Strings the arm's regex accepts.
    pub positive: Vec<String>,
    /// Strings it rejects.
    pub negative: Vec<String>,
}

/// A contextual bandit over binary contexts.
#[derive(Debug, Clone)]
pub struct Bandit {
    arms: Vec<ArmSpec>,
    dfas: Vec<Dfa>,
    examples: Vec<ArmExamples>,
    contexts: Vec<String>,
}

fn binary() -> Alphabet {
    Alphabet::new("01").unwrap_or_else(|_| unreachable!("\"01\" is a valid alphabet"))
}

fn compile(spec: &ArmSpec, alphabet: &Alphabet) -> Result<Dfa, EnvError> {
    Ok(Regex::parse(spec.regex, alphabet)?.compile(alphabet)?)
}

/// All binary strings of length `0..=max_len`, shortest first, then in lexicographic order.
pub fn binary_strings(max_len: usize) -> Vec<String> {
    strings_up_to(&['0', '1'], max_len)
}

impl Bandit {
    /// A bandit with generated contexts: for each arm, `positives` strings drawn uniformly
    /// without replacement from the binary strings of length at most [`MAX_GENERATED_LEN`]
    /// that the arm's regex accepts, and `negatives` from those it rejects (all of them when
    /// there are fewer). Seeded: the same seed gives the same context set.
    pub fn new(arms: &[ArmSpec], seed: u64) -> Result<Bandit, EnvError> {
        let alphabet = binary();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pool = binary_strings(MAX_GENERATED_LEN);
        let mut examples = Vec::with_capacity(arms.len());
        for spec in arms {
            let dfa = compile(spec, &alphabet)?;
            let (accepted, rejected): (Vec<&String>, Vec<&String>) =
                pool.iter().partition(|s| dfa.is_match(s));
            let draw = |from: &[&String], n: usize, rng: &mut ChaCha8Rng| -> Vec<String> {
                from.choose_multiple(rng, n.min(from.len()))
                    .map(|s| (*s).clone())
                    .collect()
            };
            examples.push(ArmExamples {
                positive: draw(&accepted, spec.positives, &mut rng),
                negative: draw(&rejected, spec.negatives, &mut rng),
            });
        }
        Bandit::with_examples(arms, examples)
    }

    /// A bandit whose context set is the union of the given per-arm examples (one entry per
    /// arm, in order).
    pub fn with_examples(arms: &[ArmSpec], examples: Vec<ArmExamples>) -> Result<Bandit, EnvError> {
        let alphabet = binary();
        if examples.len() != arms.len() {
            return Err(EnvError::BadExamples {
                file: String::new(),
                line: 0,
                reason: format!("{} example sets for {} arms", examples.len(), arms.len()),
            });
        }
        let dfas = arms
            .iter()
            .map(|a| compile(a, &alphabet))
            .collect::<Result<Vec<_>, _>>()?;
        let mut contexts: Vec<String> = examples
            .iter()
            .flat_map(|e| e.positive.iter().chain(&e.negative).cloned())
            .collect();
        for c in &contexts {
            alphabet.check(c)?;
        }
        contexts.sort_by(|a, b| (a.len(), a).cmp(&(b.len(), b)));
        contexts.dedup();
        if contexts.is_empty() {
            return Err(EnvError::BadExamples {
                file: String::new(),
                line: 0,
                reason: "no contexts".into(),
            });
        }
        Ok(Bandit {
            arms: arms.to_vec(),
            dfas,
            examples,
            contexts,
        })
    }

    /// A bandit whose contexts are the original examples: for each arm the first file (by name)
    /// of `dir` named `<problem>_*`, such as `no18_0110.txt` (see [`read_examples`] for the
    /// formats).
    pub fn from_example_dir(arms: &[ArmSpec], dir: &Path) -> Result<Bandit, EnvError> {
        let io = |e: std::io::Error| EnvError::Io {
            path: dir.display().to_string(),
            reason: e.to_string(),
        };
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .map_err(io)?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .collect();
        names.sort();
        let mut examples = Vec::with_capacity(arms.len());
        for spec in arms {
            let prefix = format!("{}_", spec.problem);
            let name = names
                .iter()
                .find(|n| n.starts_with(&prefix))
                .ok_or_else(|| EnvError::Io {
                    path: dir.join(format!("{prefix}*")).display().to_string(),
                    reason: format!("no example file for arm {}", spec.id),
                })?;
            examples.push(read_examples(&dir.join(name))?);
        }
        Bandit::with_examples(arms, examples)
    }

    /// The arms, in order.
    pub fn arms(&self) -> &[ArmSpec] {
        &self.arms
    }

    /// Number of arms, k.
    pub fn num_arms(&self) -> usize {
        self.arms.len()
    }

    /// Each arm's examples.
    pub fn examples(&self) -> &[ArmExamples] {
        &self.examples
    }

    /// The context set: distinct strings, shortest first.
    pub fn contexts(&self) -> &[String] {
        &self.contexts
    }

    /// Rounds of a game: 100 k.
    pub fn horizon(&self) -> usize {
        ROUNDS_PER_ARM * self.arms.len()
    }

    /// A context drawn uniformly from the context set.
    pub fn context(&self, rng: &mut dyn RngCore) -> String {
        self.contexts.choose(rng).cloned().unwrap_or_default()
    }

    /// 1 when `context` matches arm `arm`'s regex, else 0 (also 0 for an arm index out of range).
    pub fn reward(&self, arm: usize, context: &str) -> f64 {
        f64::from(u8::from(self.dfas.get(arm).is_some_and(|d| d.is_match(context))))
    }

    /// The best arm's reward for `context`.
    pub fn best_reward(&self, context: &str) -> f64 {
        (0..self.arms.len())
            .map(|a| self.reward(a, context))
            .fold(0.0, f64::max)
    }

    /// The regret of pulling `arm` on `context`: best reward minus the arm's.
    pub fn regret(&self, arm: usize, context: &str) -> f64 {
        self.best_reward(context) - self.reward(arm, context)
    }
}

/// Cumulative regret over the rounds of a game.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RegretCurve {
    cumulative: Vec<f64>,
}

impl RegretCurve {
    /// An empty curve.
    pub fn new() -> RegretCurve {
        RegretCurve::default()
    }

    /// Records one round: the best arm's reward and the pulled arm's.
    pub fn record(&mut self, best: f64, got: f64) {
        let total = self.total() + (best - got);
        self.cumulative.push(total);
    }

    /// Cumulative regret after each round.
    pub fn cumulative(&self) -> &[f64] {
        &self.cumulative
    }

    /// Regret so far.
    pub fn total(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }
}

/// Reads an example file in either of two formats: lines `+ s` / `- s` (a lone `+` or `-` is the
/// empty string; lines starting with `#` are comments), or the AlphaRegex format: free text,
/// then a line `++` followed by positives one per line, then `--` followed by negatives (blank
/// lines skipped).
pub fn read_examples(path: &Path) -> Result<ArmExamples, EnvError> {
    let text = std::fs::read_to_string(path).map_err(|e| EnvError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse_examples(&text).map_err(|(line, reason)| EnvError::BadExamples {
        file: path.display().to_string(),
        line,
        reason,
    })
}

/// Parses the text of an example file (see [`read_examples`]); errors carry the 1-based line.
pub fn parse_examples(text: &str) -> Result<ArmExamples, (usize, String)> {
    let alphabet = binary();
    let mut out = ArmExamples::default();
    let sections = text.lines().any(|l| l.trim() == "++");
    let mut section: Option<bool> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let (positive, s) = if sections {
            match line {
                "++" => {
                    section = Some(true);
                    continue;
                }
                "--" => {
                    section = Some(false);
                    continue;
                }
                "" => continue,
                _ => match section {
                    Some(p) => (p, line),
                    None => continue, // the problem's description
                },
            }
        } else if line.is_empty() || line.starts_with('#') {
            continue;
        } else if let Some(rest) = line.strip_prefix('+') {
            (true, rest.trim())
        } else if let Some(rest) = line.strip_prefix('-') {
            (false, rest.trim())
        } else {
            return Err((i + 1, format!("expected `+ string` or `- string`, got {line:?}")));
        };
        alphabet.check(s).map_err(|e| (i + 1, e.to_string()))?;
        if positive {
            &mut out.positive
        } else {
            &mut out.negative
        }
        .push(s.to_string());
    }
    if out.positive.is_empty() && out.negative.is_empty() {
        return Err((0, "no examples".into()));
    }
    Ok(out)
}
