//! The gridworld side of the figures: tasks, training demonstrations and test environments,
//! over `rerl-envs`' environments.

use std::sync::Arc;

use anyhow::{bail, Context, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rerl_envs::{GridWorld, World, WorldKind};
use rerl_lang::{Alphabet, Dfa, Regex};
use rerl_reward::Labelled;

use super::seed::derive_seed;

/// Table 3's task ids, crafting then collection.
pub const TABLE3: [&str; 10] = ["c1", "c2", "c3", "c4", "c5", "f1", "f2", "f3", "f4", "f5"];
/// Table 5's task ids (crafting).
pub const TABLE5: [&str; 5] = ["n1", "n2", "n3", "n4", "n5"];

/// Environments tried before giving up on one with a positive trajectory.
const ENV_TRIES: usize = 1000;

/// A task: a world and the demonstrator's intent.
#[derive(Clone)]
pub struct GridTask {
    /// "c1", ...
    pub id: String,
    /// "crafting" or "collection".
    pub world: String,
    /// The intent in the paper's notation.
    pub regex: String,
    /// The paper's description.
    pub description: String,
    kind: WorldKind,
    dfa: Arc<Dfa>,
}

impl GridTask {
    /// The world's alphabet.
    pub fn alphabet(&self) -> Alphabet {
        self.kind.alphabet()
    }

    /// Whether `trajectory` achieves the task.
    pub fn label(&self, trajectory: &str) -> bool {
        self.dfa.is_match(trajectory)
    }
}

/// The task with this id (Table 3 or Table 5).
pub fn task(id: &str) -> Result<GridTask> {
    let (kind, regex, description) = match id {
        "c1" => (WorldKind::Crafting, "ISW*S", "iron, station, some wood, station"),
        "c2" => (
            WorldKind::Crafting,
            "(W|I)G*(W|S)",
            "iron or wood, some gems, wood or station",
        ),
        "c3" => (WorldKind::Crafting, "(W|I)(W|I)SG*", "build a tool, some gems"),
        "c4" => (
            WorldKind::Crafting,
            "WI(G|S)W*S",
            "wood, iron, gem or station, some wood, station",
        ),
        "c5" => (
            WorldKind::Crafting,
            "(WI|IW)SGG*",
            "build a pickaxe, at least one gem",
        ),
        "f1" => (
            WorldKind::Collection,
            "(0|1)(0|1)(B|C)",
            "exactly one object of any kind",
        ),
        "f2" => (
            WorldKind::Collection,
            "(01(B|C))*",
            "any number of large blue objects",
        ),
        "f3" => (WorldKind::Collection, "((0|1)(0|1)B)*", "any number of balls"),
        "f4" => (
            WorldKind::Collection,
            "0(0|1|B|C)*0C",
            "first a large object, last a red cube",
        ),
        "f5" => (
            WorldKind::Collection,
            "(0|1)*C(10B)*",
            "first a cube, then small red balls",
        ),
        "n1" => (WorldKind::Crafting, "WISG", "wood, iron, station, gem"),
        "n2" => (WorldKind::Crafting, "(W|I|S|G)(W|I|S|G)", "2 arbitrary objects"),
        "n3" => (
            WorldKind::Crafting,
            "WIS|WSI|IWS|ISW|SWI|SIW",
            "wood, iron, station once each",
        ),
        "n4" => (
            WorldKind::Crafting,
            "(W|I|S)(W|I|S)",
            "wood, iron or station twice",
        ),
        "n5" => (
            WorldKind::Crafting,
            "WISG|GSIW|WGSI|WSIG",
            "4 sequences, no structure",
        ),
        other => bail!(
            "unknown task {other:?}; known: {} {}",
            TABLE3.join(" "),
            TABLE5.join(" ")
        ),
    };
    let alphabet = kind.alphabet();
    let dfa = Regex::parse(regex, &alphabet)
        .and_then(|r| r.compile(&alphabet))
        .with_context(|| format!("task {id}: compiling {regex}"))?;
    Ok(GridTask {
        id: id.to_string(),
        world: kind.name().to_string(),
        regex: regex.to_string(),
        description: description.to_string(),
        kind,
        dfa: Arc::new(dfa),
    })
}

/// The trajectories of the first environment drawn from `seed` that has a positive trajectory
/// (appendix B.4 resamples training environments so; we do the same for test environments,
/// where the AUC is undefined without a positive).
fn environment_with_positive(task: &GridTask, seed: u64) -> Result<Vec<String>> {
    for attempt in 0..ENV_TRIES {
        let env_seed = if attempt == 0 {
            seed
        } else {
            derive_seed(seed, &format!("resample{attempt}"))
        };
        let world = World::sample(task.kind, env_seed)
            .with_context(|| format!("task {}: sampling an environment", task.id))?;
        let trajectories = world.trajectories();
        if trajectories.iter().any(|t| task.label(t)) {
            return Ok(trajectories);
        }
    }
    bail!(
        "task {}: no environment with a positive trajectory in {ENV_TRIES} tries",
        task.id
    )
}

/// A test environment's trajectories.
pub fn test_environment(task: &GridTask, seed: u64) -> Result<Vec<String>> {
    environment_with_positive(task, seed)
}

/// 2N demonstrations of appendix B.4 from the training environment of `env_seed`: N positive
/// and N negative without replacement; with N' < N positives all of them and 2N - N'
/// negatives; all trajectories when there are at most 2N.
pub fn demonstrations(task: &GridTask, n: usize, env_seed: u64, demo_seed: u64) -> Result<Vec<Labelled>> {
    let trajectories = environment_with_positive(task, env_seed)?;
    let mut rng = ChaCha8Rng::seed_from_u64(demo_seed);
    if trajectories.len() <= 2 * n {
        return Ok(trajectories
            .into_iter()
            .map(|t| {
                let label = task.label(&t);
                Labelled::new(t, label)
            })
            .collect());
    }
    let (mut positive, mut negative): (Vec<String>, Vec<String>) =
        trajectories.into_iter().partition(|t| task.label(t));
    positive.shuffle(&mut rng);
    negative.shuffle(&mut rng);
    let take_positive = positive.len().min(n);
    let take_negative = (2 * n - take_positive).min(negative.len());
    // Few negatives (a permissive intent): fill up with positives to keep 2N.
    let take_positive = (2 * n - take_negative).min(positive.len());
    let mut demos: Vec<Labelled> = positive
        .into_iter()
        .take(take_positive)
        .map(|t| Labelled::new(t, true))
        .chain(
            negative
                .into_iter()
                .take(take_negative)
                .map(|t| Labelled::new(t, false)),
        )
        .collect();
    demos.shuffle(&mut rng);
    Ok(demos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tasks_compile_and_label() -> Result<()> {
        for id in TABLE3.iter().chain(&TABLE5) {
            task(id)?;
        }
        let c1 = task("c1")?;
        assert!(c1.label("ISWWS") && !c1.label("ISW"));
        assert!(task("x9").is_err());
        Ok(())
    }

    #[test]
    fn demonstrations_follow_b4() -> Result<()> {
        let c5 = task("c5")?;
        let demos = demonstrations(&c5, 3, 1, 2)?;
        assert_eq!(demos.len(), 6);
        let positives = demos.iter().filter(|d| d.label).count();
        assert!((1..=3).contains(&positives));
        for d in &demos {
            assert_eq!(d.label, c5.label(&d.trajectory));
        }
        assert_eq!(demos, demonstrations(&c5, 3, 1, 2)?);
        Ok(())
    }
}
