//! The model registry: every reward model an experiment can name, with its settings.
//!
//! [`ModelSpec`] is the one table: a spec file lists models as `[[models]]` tables whose `model`
//! key picks the variant (`"RERL"`, `"LSTM-LM"`, ...) and whose other keys are that model's
//! settings (each with the paper's value as its default); a cell carries the resolved
//! `ModelSpec`, so a record says exactly which model produced it. Adding a model is one variant
//! here, its arm in [`ModelSpec::name`] and [`ModelSpec::build`] (see `experiments/README.md`).

use std::time::Duration;

use rerl_baselines::{
    Cls, ContextEncoder, DecisionTreeModel, Edsm, EdsmConfig, Head, Lm, LogisticRegressionModel, Lstm,
    LstmClsConfig, LstmConfig, LstmLmConfig, MergeOrder, MlpConfig, MlpModel, MomentumSgdConfig,
    RandomForestModel, RandomModel, Rpni, RpniConfig,
};
use rerl_lang::{Alphabet, CostModel, LangError};
use rerl_reward::{Labelled, Rerl, RerlConfig, RewardModel, Unanimous};
use rerl_synth::Limits;
use serde::{Deserialize, Serialize};

pub use crate::fit::{FitNote, FitStatus, FitTally};
pub use crate::model_kind::ModelKind;
use crate::Result;

/// A model and its settings. Serialised with the model's name under `model`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model")]
pub enum ModelSpec {
    /// RERL: the K cheapest consistent regexes (equation 1 of the paper).
    #[serde(rename = "RERL")]
    Rerl(RerlSpec),
    /// The reward-conditioned LSTM language model.
    #[serde(rename = "LSTM-LM")]
    LstmLm(LstmSpec),
    /// The bidirectional LSTM classifier.
    #[serde(rename = "LSTM-CLS")]
    LstmCls(LstmSpec),
    /// Logistic regression on the bandit's context encoding.
    #[serde(rename = "Logistic regression")]
    LogisticRegression(LogisticSpec),
    /// A decision tree on the bandit's context encoding.
    #[serde(rename = "Decision tree")]
    DecisionTree(NoSettings),
    /// A random forest on the bandit's context encoding.
    #[serde(rename = "Random forest")]
    RandomForest(ForestSpec),
    /// A multi-layer perceptron on the bandit's context encoding.
    #[serde(rename = "MLP")]
    Mlp(MlpSpec),
    /// Uniformly random scores.
    #[serde(rename = "Random")]
    Random(NoSettings),
    /// RPNI: a DFA learned by red-blue state merging (scores 1 where it accepts, else 0).
    #[serde(rename = "RPNI")]
    Rpni(AutomatonSpec),
    /// EDSM: a DFA learned by evidence-driven state merging (scores 1 where it accepts, else 0).
    #[serde(rename = "EDSM")]
    Edsm(AutomatonSpec),
    /// RERL rewarding only what all of its K cheapest consistent regexes accept
    /// (`rerl_reward::Unanimous`; they differ on the demonstrations' infixes, never on test data).
    #[serde(rename = "RERL-unanimous")]
    RerlUnanimous(RerlSpec),
}

/// A cost model as a spec spells it (a preset, `table2`, `table4`, `uniform`, or the textual
/// form `symbol=10,concat=5,...`), parsed once, when it is read. It serialises as spelt, so a
/// spec's hash does not change; a resolved cell spells it out in the textual form.
#[derive(Debug, Clone, PartialEq)]
pub struct Cost {
    spelling: String,
    model: CostModel,
}

impl Cost {
    /// Parses `spelling`.
    pub fn parse(spelling: &str) -> Result<Cost, LangError> {
        Ok(Cost {
            spelling: spelling.to_string(),
            model: CostModel::parse(spelling)?,
        })
    }

    /// The parsed cost model.
    pub fn model(&self) -> &CostModel {
        &self.model
    }

    /// As the spec spelt it.
    pub fn spelling(&self) -> &str {
        &self.spelling
    }

    /// The same cost model in its textual form (what cells hold).
    fn spelt_out(&self) -> Cost {
        Cost {
            spelling: self.model.to_string(),
            model: self.model,
        }
    }
}

impl Serialize for Cost {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.spelling)
    }
}

impl<'de> Deserialize<'de> for Cost {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Cost, D::Error> {
        let spelling = String::deserialize(deserializer)?;
        Cost::parse(&spelling).map_err(|e| serde::de::Error::custom(format!("cost {spelling:?}: {e}")))
    }
}

/// RERL's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RerlSpec {
    /// The cost model: a preset (`table2`, `table4`, `uniform`) or the textual form
    /// `symbol=10,concat=5,...`; a cell holds the textual form.
    pub cost: Cost,
    /// K, the regexes of the posterior.
    pub k: usize,
    /// Penalty per misclassified demonstration (noise tolerance); none: every demonstration
    /// must be classified correctly.
    pub noise_lambda: Option<u32>,
    /// Wall-clock limit of one synthesis, seconds.
    pub time_limit_s: u64,
    /// Memory limit of one synthesis, MiB (the synthesizer's default, 768; left out of cells
    /// at the default, so that records made before it was a field keep their hashes).
    #[serde(skip_serializing_if = "is_default_memory")]
    pub memory_mib: u64,
    /// Where the K > 1 solutions must differ (left out of cells at the default, `test`, so that
    /// records made before it was a field keep their hashes).
    #[serde(skip_serializing_if = "DistinctOn::is_test")]
    pub distinct_on: DistinctOn,
    /// Which of the regexes sharing the least cost a K = 1 fit of figures 2, 3 and 7 is scored
    /// with (the tie census, issue 23; left out of cells at the default, `first`, so that
    /// records made before it was a field keep their hashes).
    #[serde(skip_serializing_if = "Ties::is_first")]
    pub ties: Ties,
}

/// Which least-cost regex a K = 1 fit is scored with: a reading the paper leaves open (its
/// synthesizer breaks ties in its own order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ties {
    /// The first the search finds (its enumeration order): the paper reading.
    #[default]
    First,
    /// The one with the lowest mean AP over the cell's test environments (an oracle choice:
    /// how low the reading can go).
    Worst,
    /// The one with the highest mean AP (how high it can go).
    Best,
}

impl Ties {
    fn is_first(&self) -> bool {
        *self == Ties::First
    }
}

/// The strings on which RERL's K > 1 solutions must differ: a reading the paper leaves open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistinctOn {
    /// Every trajectory of the cell's test environments (transductive: the model sees the
    /// unlabelled test data).
    #[default]
    Test,
    /// The training demonstrations' infixes only (inductive).
    Train,
}

impl DistinctOn {
    fn is_test(&self) -> bool {
        *self == DistinctOn::Test
    }
}

/// The synthesizer's default memory limit, MiB ([`Limits::default`]).
const DEFAULT_MEMORY_MIB: u64 = 768;

fn is_default_memory(mib: &u64) -> bool {
    *mib == DEFAULT_MEMORY_MIB
}

impl RerlSpec {
    /// RERL's configuration over `alphabet`, its K > 1 solutions distinct on `universe` too.
    fn config(&self, alphabet: &Alphabet, universe: &[String]) -> RerlConfig {
        RerlConfig {
            cost: *self.cost.model(),
            k: self.k,
            limits: Limits {
                timeout: Some(Duration::from_secs(self.time_limit_s)),
                max_bytes: usize::try_from(self.memory_mib)
                    .ok()
                    .and_then(|mib| mib.checked_mul(1 << 20)),
                ..Limits::default()
            },
            alphabet: Some(alphabet.clone()),
            noise_lambda: self.noise_lambda,
            universe: universe.to_vec(),
            // One synthesis thread per cell (cells run in parallel with --jobs): a search that
            // ends on its memory limit depends on the thread count, and a record must not depend
            // on the machine's cores.
            threads: Some(1),
        }
    }
}

impl Default for RerlSpec {
    fn default() -> Self {
        RerlSpec {
            cost: Cost {
                spelling: "table4".to_string(),
                model: CostModel::table4(),
            },
            k: 1,
            noise_lambda: None,
            time_limit_s: 60,
            memory_mib: DEFAULT_MEMORY_MIB,
            distinct_on: DistinctOn::Test,
            ties: Ties::First,
        }
    }
}

/// The settings of LSTM-LM and LSTM-CLS (defaults: the paper's, appendix B.3; the learning rate's
/// default differs per model and is filled in by [`ModelSpec::resolve`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LstmSpec {
    /// Hidden units.
    pub hidden: usize,
    /// SGD learning rate (paper: 0.01 for LSTM-LM, 0.001 for LSTM-CLS).
    pub learning_rate: Option<f64>,
    /// SGD momentum.
    pub momentum: f64,
    /// Full-batch iterations per fit, and per refit in the interactive setting.
    pub iterations: usize,
}

impl LstmSpec {
    /// The LSTM of head `H` with these settings (the head's learning rate from the paper when
    /// none is given).
    fn build<H: Head>(&self, seed: u64, alphabet: &Alphabet) -> Lstm<H> {
        Lstm::with_alphabet(
            LstmConfig {
                hidden: self.hidden,
                iterations: self.iterations,
                refit_iterations: self.iterations,
                sgd: MomentumSgdConfig {
                    learning_rate: self.learning_rate.unwrap_or(H::SGD.learning_rate),
                    momentum: self.momentum,
                },
                seed,
                head: H::default(),
            },
            alphabet.clone(),
        )
    }
}

impl Default for LstmSpec {
    fn default() -> Self {
        LstmSpec {
            hidden: 8,
            learning_rate: None,
            momentum: 0.9,
            iterations: 6000,
        }
    }
}

/// Logistic regression's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogisticSpec {
    /// L2 regularisation strength.
    pub alpha: f64,
}

impl Default for LogisticSpec {
    fn default() -> Self {
        LogisticSpec { alpha: 1.0 }
    }
}

/// The random forest's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForestSpec {
    /// Trees.
    pub trees: u16,
}

impl Default for ForestSpec {
    fn default() -> Self {
        ForestSpec { trees: 100 }
    }
}

/// The MLP's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MlpSpec {
    /// Hidden units.
    pub hidden: usize,
    /// Adam iterations per fit.
    pub iterations: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
}

impl Default for MlpSpec {
    fn default() -> Self {
        let d = MlpConfig::default();
        MlpSpec {
            hidden: d.hidden,
            iterations: d.iterations,
            learning_rate: d.learning_rate,
        }
    }
}

/// The settings of the state-merging DFA learners (RPNI, EDSM).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutomatonSpec {
    /// The merge order: `shortlex` (the published algorithm) or `first_seen` (AALpy 2.0's).
    pub order: MergeOrderSpec,
}

/// [`MergeOrder`] as a spec file spells it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MergeOrderSpec {
    /// Length-lexicographic order of the states' strings (the published algorithm).
    #[default]
    Shortlex,
    /// AALpy 2.0's order: by length, ties in the order the states were met.
    FirstSeen,
}

impl From<MergeOrderSpec> for MergeOrder {
    fn from(order: MergeOrderSpec) -> MergeOrder {
        match order {
            MergeOrderSpec::Shortlex => MergeOrder::ShortLex,
            MergeOrderSpec::FirstSeen => MergeOrder::FirstSeen,
        }
    }
}

/// A model without settings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoSettings {}

/// What a model is built for: the alphabet of its trajectories and, for the bandit's
/// classifiers, the contexts their encoding must cover.
pub struct ModelInput<'a> {
    /// The alphabet.
    pub alphabet: &'a Alphabet,
    /// Every context of the bandit (empty elsewhere).
    pub contexts: &'a [String],
    /// The trajectories the model will score, where the cell knows them before the fit (the
    /// union of its test environments): RERL's K > 1 solutions are distinct on them (equation
    /// 1), beyond the demonstrations' infix closure. Not used with K = 1, whose answer does not
    /// depend on it.
    pub universe: &'a [String],
}

impl<'a> ModelInput<'a> {
    /// The input of a model of trajectories (no bandit contexts).
    pub fn trajectories(alphabet: &'a Alphabet, universe: &'a [String]) -> ModelInput<'a> {
        ModelInput {
            alphabet,
            contexts: &[],
            universe,
        }
    }
}

impl ModelSpec {
    /// Which model this is.
    pub fn kind(&self) -> ModelKind {
        match self {
            ModelSpec::Rerl(_) => ModelKind::Rerl,
            ModelSpec::LstmLm(_) => ModelKind::LstmLm,
            ModelSpec::LstmCls(_) => ModelKind::LstmCls,
            ModelSpec::LogisticRegression(_) => ModelKind::LogisticRegression,
            ModelSpec::DecisionTree(_) => ModelKind::DecisionTree,
            ModelSpec::RandomForest(_) => ModelKind::RandomForest,
            ModelSpec::Mlp(_) => ModelKind::Mlp,
            ModelSpec::Random(_) => ModelKind::Random,
            ModelSpec::Rpni(_) => ModelKind::Rpni,
            ModelSpec::Edsm(_) => ModelKind::Edsm,
            ModelSpec::RerlUnanimous(_) => ModelKind::RerlUnanimous,
        }
    }

    /// The name in keys, records, tables and legends.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The settings with every default made explicit (presets as their textual form, the
    /// LSTMs' learning rates), so that a cell's hash does not depend on how the spec spelt them.
    pub fn resolve(&self) -> ModelSpec {
        match self {
            ModelSpec::Rerl(r) => ModelSpec::Rerl(RerlSpec {
                cost: r.cost.spelt_out(),
                ..r.clone()
            }),
            ModelSpec::RerlUnanimous(r) => ModelSpec::RerlUnanimous(RerlSpec {
                cost: r.cost.spelt_out(),
                ..r.clone()
            }),
            ModelSpec::LstmLm(l) => ModelSpec::LstmLm(LstmSpec {
                learning_rate: Some(
                    l.learning_rate
                        .unwrap_or(LstmLmConfig::default().sgd.learning_rate),
                ),
                ..l.clone()
            }),
            ModelSpec::LstmCls(l) => ModelSpec::LstmCls(LstmSpec {
                learning_rate: Some(
                    l.learning_rate
                        .unwrap_or(LstmClsConfig::default().sgd.learning_rate),
                ),
                ..l.clone()
            }),
            other => other.clone(),
        }
    }

    /// A fresh, unfitted model seeded with `seed`.
    pub fn build(&self, input: &ModelInput<'_>, seed: u64) -> Result<Model> {
        let alphabet = input.alphabet.clone();
        let encoder = || ContextEncoder::for_contexts(alphabet.clone(), input.contexts);
        Ok(match self {
            ModelSpec::Rerl(r) => Model::Rerl(Box::new(Rerl::new(r.config(
                &alphabet,
                if r.k > 1 && r.distinct_on == DistinctOn::Test {
                    input.universe
                } else {
                    &[]
                },
            )))),
            // The K regexes differ on the demonstrations' infixes only: no test data.
            ModelSpec::RerlUnanimous(r) => {
                Model::Unanimous(Box::new(Unanimous::new(r.config(&alphabet, &[]))))
            }
            ModelSpec::LstmLm(l) => Model::Other(Box::new(l.build::<Lm>(seed, &alphabet))),
            ModelSpec::LstmCls(l) => Model::Other(Box::new(l.build::<Cls>(seed, &alphabet))),
            ModelSpec::LogisticRegression(s) => {
                Model::Other(Box::new(LogisticRegressionModel::new(encoder(), s.alpha)))
            }
            ModelSpec::DecisionTree(_) => Model::Other(Box::new(DecisionTreeModel::new(encoder(), seed))),
            ModelSpec::RandomForest(s) => {
                Model::Other(Box::new(RandomForestModel::new(encoder(), s.trees, seed)))
            }
            ModelSpec::Mlp(s) => Model::Other(Box::new(MlpModel::new(
                encoder(),
                MlpConfig {
                    hidden: s.hidden,
                    iterations: s.iterations,
                    learning_rate: s.learning_rate,
                    seed,
                },
            ))),
            ModelSpec::Random(_) => Model::Other(Box::new(RandomModel::new(seed))),
            ModelSpec::Rpni(a) => Model::Other(Box::new(Rpni::new(RpniConfig {
                order: a.order.into(),
            }))),
            ModelSpec::Edsm(a) => Model::Other(Box::new(Edsm::new(EdsmConfig {
                order: a.order.into(),
            }))),
        })
    }
}

/// A model; RERL kept typed so that its regex can be recorded.
pub enum Model {
    /// RERL (boxed: it is much larger than the other variant).
    Rerl(Box<Rerl>),
    /// RERL rewarding what all of its K regexes accept (typed, like RERL, so that a search cut
    /// by a limit is recorded as partial).
    Unanimous(Box<Unanimous>),
    /// Any other reward model.
    Other(Box<dyn RewardModel>),
}

impl Model {
    /// The model behind the common trait.
    pub fn as_dyn(&self) -> &dyn RewardModel {
        match self {
            Model::Rerl(m) => m.as_ref(),
            Model::Unanimous(m) => m.as_ref(),
            Model::Other(m) => m.as_ref(),
        }
    }

    fn as_dyn_mut(&mut self) -> &mut dyn RewardModel {
        match self {
            Model::Rerl(m) => m.as_mut(),
            Model::Unanimous(m) => m.as_mut(),
            Model::Other(m) => m.as_mut(),
        }
    }

    /// Whether this is RERL.
    pub fn is_rerl(&self) -> bool {
        matches!(self, Model::Rerl(_))
    }

    /// RERL's cheapest regex after a fit (none for other models).
    pub fn regex(&self) -> Option<String> {
        match self {
            Model::Rerl(m) => m.explain().first().map(|e| e.regex.clone()),
            Model::Unanimous(m) => m.rerl().explain().first().map(|e| e.regex.clone()),
            Model::Other(_) => None,
        }
    }

    /// Fits (or, with `refit`, continues training on the whole of `data`) and says how it went:
    /// a synthesis that hits its time limit is an outcome of the experiment, not a crash.
    pub fn fit(&mut self, data: &[Labelled], refit: bool) -> FitNote {
        let inner = self.as_dyn_mut();
        let outcome = if refit { inner.refit(data) } else { inner.fit(data) };
        let mut status = FitStatus::from(outcome);
        let rerl = match &*self {
            Model::Rerl(m) => Some(m.as_ref()),
            Model::Unanimous(m) => Some(m.rerl()),
            Model::Other(_) => None,
        };
        if let (FitStatus::Ok, Some(m)) = (&status, rerl) {
            if let Some(stop) = m.last_stop_reason().filter(|_| !m.fit_is_proven()) {
                status = FitStatus::Partial {
                    stop,
                    bound: m.last_lower_bound(),
                };
            }
        }
        let regex = self.regex().filter(|_| status.is_fitted());
        FitNote { status, regex }
    }

    /// Scores of `trajectories` under a fitted model, or all zeros after a failed fit (a
    /// constant ranking, whose AP is the positive rate).
    pub fn scores(&self, note: &FitNote, trajectories: &[String]) -> Result<Vec<f64>> {
        if !note.status.is_fitted() {
            return Ok(vec![0.0; trajectories.len()]);
        }
        let refs: Vec<&str> = trajectories.iter().map(String::as_str).collect();
        Ok(self.as_dyn().score_all(&refs)?)
    }
}

#[cfg(test)]
mod tests {
    use rerl_lang::Regex;
    use rerl_reward::RewardError;
    use rerl_synth::StopReason;

    use super::*;

    #[test]
    fn the_memory_limit_default_matches_the_synthesizer_and_stays_out_of_cells() {
        assert_eq!(
            Limits::default().max_bytes,
            Some((DEFAULT_MEMORY_MIB as usize) << 20)
        );
        let text = serde_json::to_string(&RerlSpec::default()).unwrap();
        assert!(!text.contains("memory_mib"), "{text}");
        let text = serde_json::to_string(&RerlSpec {
            memory_mib: 4096,
            ..RerlSpec::default()
        })
        .unwrap();
        assert!(text.contains("\"memory_mib\":4096"), "{text}");
    }

    #[test]
    fn a_noisy_search_cut_by_a_limit_is_partial_not_ok() {
        let demos: Vec<Labelled> = ["ab", "abab", "aab", "abb", "ba", "b", "aa", "bba"]
            .iter()
            .enumerate()
            .map(|(i, s)| Labelled::new(*s, i < 4))
            .collect();
        let alphabet = Alphabet::new("ab").unwrap();
        let fit = |max_languages: Option<usize>| {
            let mut model = Model::Rerl(Box::new(Rerl::new(RerlConfig {
                alphabet: Some(alphabet.clone()),
                noise_lambda: Some(1000),
                limits: Limits {
                    max_languages,
                    ..Limits::default()
                },
                threads: Some(1),
                ..RerlConfig::default()
            })));
            let note = model.fit(&demos, false);
            (
                note,
                model.scores(
                    &FitNote {
                        status: FitStatus::Ok,
                        regex: None,
                    },
                    &["ab".to_string()],
                ),
            )
        };
        let (proven, _) = fit(None);
        assert_eq!(proven.status, FitStatus::Ok, "{proven:?}");
        let (cut, scores) = fit(Some(3));
        let FitStatus::Partial { stop, .. } = cut.status else {
            panic!("{cut:?}");
        };
        assert_ne!(stop, StopReason::Found);
        assert!(cut.status.is_fitted() && !cut.status.is_ok());
        let mut tally = FitTally::default();
        tally.add(&cut.status);
        tally.add(&proven.status);
        assert_eq!((tally.partial, tally.unfitted()), (1, 0));
        assert!(tally
            .partial_note()
            .starts_with(" 1 RERL fit(s) ended on a search limit"));
        assert!(cut.regex.is_some(), "a partial fit keeps its regex");
        // The regex the cut search scores with is the cheapest it had found: its score of "ab"
        // is exact (1 where the regex accepts, else 0).
        let accepts = Regex::parse(cut.regex.as_deref().unwrap_or_default(), &alphabet)
            .unwrap()
            .compile(&alphabet)
            .unwrap()
            .is_match("ab");
        assert_eq!(scores.unwrap(), vec![f64::from(u8::from(accepts))]);
        let text = serde_json::to_string(&cut).unwrap();
        assert!(text.contains("\"status\":\"partial\""), "{text}");
    }

    #[test]
    fn rerl_top_k_is_distinct_on_the_cells_universe() {
        // On the demonstrations' closure alone {ε, a} only two languages separate "a" from ε;
        // the cell's trajectories "aa" and "aaa" separate more.
        let alphabet = Alphabet::new("a").unwrap();
        let demos = [Labelled::new("a", true), Labelled::new("", false)];
        let spec = ModelSpec::Rerl(RerlSpec {
            k: 3,
            ..RerlSpec::default()
        });
        let universe = ["aa".to_string(), "aaa".to_string()];
        let fitted = |spec: &ModelSpec, universe: &[String]| {
            let input = ModelInput {
                alphabet: &alphabet,
                contexts: &[],
                universe,
            };
            let mut model = spec.build(&input, 0).unwrap();
            assert!(model.fit(&demos, false).status.is_ok());
            let Model::Rerl(rerl) = model else { unreachable!() };
            rerl.regexes()
                .into_iter()
                .map(|r| r.compile(&alphabet).unwrap())
                .collect::<Vec<_>>()
        };
        assert_eq!(fitted(&spec, &[]).len(), 1);
        // Inductive: distinct on the demonstrations only, whatever the cell's universe.
        let inductive = ModelSpec::Rerl(RerlSpec {
            k: 3,
            distinct_on: DistinctOn::Train,
            ..RerlSpec::default()
        });
        assert_eq!(fitted(&inductive, &universe).len(), 1);
        let text = serde_json::to_string(&inductive).unwrap();
        assert!(text.contains("\"distinct_on\":\"train\""), "{text}");
        assert!(!serde_json::to_string(&spec).unwrap().contains("distinct_on"));
        let dfas = fitted(&spec, &universe);
        assert_eq!(dfas.len(), 3);
        let on = |d: &rerl_lang::Dfa| universe.iter().map(|s| d.is_match(s)).collect::<Vec<_>>();
        for (i, a) in dfas.iter().enumerate() {
            for b in &dfas[i + 1..] {
                // Every one accepts "a" and rejects ε: they must differ on the universe.
                assert_ne!(on(a), on(b));
            }
        }
    }

    #[test]
    fn names_round_trip_through_serde() {
        for spec in [
            ModelSpec::Rerl(RerlSpec::default()),
            ModelSpec::LstmLm(LstmSpec::default()),
            ModelSpec::LstmCls(LstmSpec::default()),
            ModelSpec::LogisticRegression(LogisticSpec::default()),
            ModelSpec::DecisionTree(NoSettings {}),
            ModelSpec::RandomForest(ForestSpec::default()),
            ModelSpec::Mlp(MlpSpec::default()),
            ModelSpec::Random(NoSettings {}),
            ModelSpec::Rpni(AutomatonSpec::default()),
            ModelSpec::Edsm(AutomatonSpec {
                order: MergeOrderSpec::FirstSeen,
            }),
            ModelSpec::RerlUnanimous(RerlSpec {
                k: 5,
                ..RerlSpec::default()
            }),
        ] {
            let json = serde_json::to_value(&spec).unwrap();
            assert_eq!(json["model"], spec.name());
            assert_eq!(serde_json::from_value::<ModelSpec>(json).unwrap(), spec);
        }
    }

    #[test]
    fn fit_status_keeps_the_old_record_shape() {
        let ok = FitNote {
            status: FitStatus::Ok,
            regex: Some("I(W|S)*".into()),
        };
        let text = r#"{"regex":"I(W|S)*","status":"ok"}"#;
        assert_eq!(serde_json::from_str::<FitNote>(text).unwrap(), ok);
        let limit: FitStatus = Err(RewardError::Limit {
            model: "RERL".into(),
            stop: StopReason::Timeout,
        })
        .into();
        assert_eq!(
            limit,
            FitStatus::Limit {
                stop: StopReason::Timeout
            }
        );
        let json = serde_json::to_string(&FitNote {
            status: limit,
            regex: None,
        })
        .unwrap();
        assert!(json.contains(r#""status":"limit""#) && json.contains(r#""stop":"timeout""#));
        assert!(json.contains(r#""regex":"""#), "{json}");
        let none: FitNote = serde_json::from_str(&json).unwrap();
        assert_eq!(none.regex, None);
        let failed: FitStatus = Err(RewardError::fit("RERL", "a contradiction")).into();
        assert_eq!(
            failed,
            FitStatus::Failed {
                error: "RERL: fitting failed: a contradiction".into()
            }
        );
    }

    #[test]
    fn resolve_spells_presets_out() {
        let r = ModelSpec::Rerl(RerlSpec::default()).resolve();
        let ModelSpec::Rerl(r) = r else { panic!() };
        assert_eq!(*r.cost.model(), CostModel::table4());
        assert!(r.cost.spelling().contains("symbol=10"));
        assert_eq!(serde_json::to_value(&r.cost).unwrap(), r.cost.spelling());
        let l = ModelSpec::LstmCls(LstmSpec::default()).resolve();
        assert_eq!(
            l,
            ModelSpec::LstmCls(LstmSpec {
                learning_rate: Some(0.001),
                ..LstmSpec::default()
            })
        );
        let zero = [ModelSpec::Rerl(RerlSpec {
            k: 0,
            ..RerlSpec::default()
        })];
        let e = crate::check::valid_models("models", &zero).unwrap_err();
        assert_eq!(e.key, "models[0]");
        assert!(matches!(e.problem, crate::check::SpecProblem::NoRegexes));
    }
}
