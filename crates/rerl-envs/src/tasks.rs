//! The gridworld tasks as data: the ten intents of Table 3 and the five of Table 5.
//!
//! Each [`Task`] keeps its regex as the paper's text (with the union operators that the PDF lost
//! restored, NOTES.md section 1); [`Task::regex`] parses it over its world's alphabet and
//! [`Task::label`] matches trajectories with the compiled DFA (built once per task).

use std::sync::OnceLock;

use rerl_lang::{Dfa, Regex};

use crate::world::WorldKind;
use crate::EnvError;

/// Which table of the paper a task comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum TaskSet {
    /// Table 3: five structured tasks per gridworld (`c1`..`c5`, `f1`..`f5`).
    Structured,
    /// Table 5 (appendix B.1): non-structured crafting tasks (`n1`..`n5`).
    NonStructured,
}

/// A demonstrator intent: a regex over a gridworld's alphabet.
#[derive(Debug)]
pub struct Task {
    /// Short id: `c1`..`c5`, `f1`..`f5`, `n1`..`n5`.
    pub id: &'static str,
    /// The world the task lives in.
    pub world: WorldKind,
    /// The table it comes from.
    pub set: TaskSet,
    /// The intent in the paper's notation (`|` for union).
    pub regex: &'static str,
    /// The paper's description.
    pub description: &'static str,
    dfa: OnceLock<Dfa>,
}

const fn task(
    id: &'static str,
    world: WorldKind,
    set: TaskSet,
    regex: &'static str,
    description: &'static str,
) -> Task {
    Task {
        id,
        world,
        set,
        regex,
        description,
        dfa: OnceLock::new(),
    }
}

use TaskSet::{NonStructured, Structured};
use WorldKind::{Collection, Crafting};

/// All fifteen tasks, in table order.
pub static TASKS: [Task; 15] = [
    task(
        "c1",
        Crafting,
        Structured,
        "ISW*S",
        "iron, station, some wood, station",
    ),
    task(
        "c2",
        Crafting,
        Structured,
        "(W|I)G*(W|S)",
        "iron or wood, some gems, wood or station",
    ),
    task(
        "c3",
        Crafting,
        Structured,
        "(W|I)(W|I)SG*",
        "build a tool (two of wood or iron, station), some gems",
    ),
    task(
        "c4",
        Crafting,
        Structured,
        "WI(G|S)W*S",
        "wood, iron, gem or station, some wood, station",
    ),
    task(
        "c5",
        Crafting,
        Structured,
        "(WI|IW)SGG*",
        "build a pickaxe (wood and iron, station), at least one gem",
    ),
    task(
        "f1",
        Collection,
        Structured,
        "(0|1)(0|1)(B|C)",
        "collect exactly one object, of any kind",
    ),
    task(
        "f2",
        Collection,
        Structured,
        "(01(B|C))*",
        "collect any number of large blue objects",
    ),
    task(
        "f3",
        Collection,
        Structured,
        "((0|1)(0|1)B)*",
        "collect any number of balls",
    ),
    task(
        "f4",
        Collection,
        Structured,
        "0(0|1|B|C)*0C",
        "first a large object, last a red cube",
    ),
    task(
        "f5",
        Collection,
        Structured,
        "(0|1)*C(10B)*",
        "first a cube, then any number of small red balls",
    ),
    task("n1", Crafting, NonStructured, "WISG", "wood, iron, station, gem"),
    task(
        "n2",
        Crafting,
        NonStructured,
        "(W|I|S|G)(W|I|S|G)",
        "interact with 2 arbitrary objects",
    ),
    task(
        "n3",
        Crafting,
        NonStructured,
        "WIS|WSI|IWS|ISW|SWI|SIW",
        "interact with wood, iron, station once, in any order",
    ),
    task(
        "n4",
        Crafting,
        NonStructured,
        "(W|I|S)(W|I|S)",
        "interact with wood or iron or station twice",
    ),
    task(
        "n5",
        Crafting,
        NonStructured,
        "WISG|GSIW|WGSI|WSIG",
        "4 length-4 sequences with no explicit structure",
    ),
];

impl Task {
    /// The task with id `id`.
    ///
    /// ```
    /// let c5 = rerl_envs::Task::get("c5")?;
    /// assert!(c5.label("IWSGG") && !c5.label("IWS"));
    /// assert!(rerl_envs::Task::get("c9").is_err());
    /// # Ok::<(), rerl_envs::EnvError>(())
    /// ```
    pub fn get(id: &str) -> Result<&'static Task, EnvError> {
        TASKS
            .iter()
            .find(|t| t.id == id)
            .ok_or_else(|| EnvError::UnknownTask {
                id: id.to_string(),
                known: TASKS.iter().map(|t| t.id).collect::<Vec<_>>().join(", "),
            })
    }

    /// The tasks of one world and table, in order.
    pub fn of(world: WorldKind, set: TaskSet) -> impl Iterator<Item = &'static Task> {
        TASKS.iter().filter(move |t| t.world == world && t.set == set)
    }

    /// The regex, parsed over the world's alphabet.
    pub fn regex(&self) -> Result<Regex, EnvError> {
        Ok(Regex::parse(self.regex, &self.world.alphabet())?)
    }

    /// The regex compiled to a minimal DFA over the world's alphabet.
    pub fn compile(&self) -> Result<Dfa, EnvError> {
        Ok(self.regex()?.compile(&self.world.alphabet())?)
    }

    /// The compiled DFA, built on first use.
    pub fn dfa(&self) -> &Dfa {
        // The fifteen regexes are constants; `every_task_compiles` checks that they compile.
        self.dfa
            .get_or_init(|| self.compile().expect("the task table's regexes compile (tested)"))
    }

    /// True when `trajectory` fulfils the intent (the ground-truth reward).
    pub fn label(&self, trajectory: &str) -> bool {
        self.dfa().is_match(trajectory)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_compiles_and_ids_are_unique() {
        let mut ids: Vec<&str> = TASKS.iter().map(|t| t.id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 15);
        for t in &TASKS {
            t.compile().unwrap_or_else(|e| panic!("{}: {e}", t.id));
        }
        assert_eq!(Task::of(Crafting, Structured).count(), 5);
        assert_eq!(Task::of(Collection, Structured).count(), 5);
        assert_eq!(Task::of(Crafting, NonStructured).count(), 5);
    }

    /// Hand-written membership for each task, independent of the regex engine.
    #[test]
    fn labels_agree_with_hand_written_rules() {
        let cases: &[(&str, &[&str], &[&str])] = &[
            ("c1", &["ISS", "ISWWS"], &["IS", "ISWW", "WISS"]),
            ("c2", &["WW", "IS", "WGGS"], &["W", "GS", "WGI"]),
            ("c3", &["WIS", "IISGG"], &["WS", "WISW"]),
            ("c4", &["WIGS", "WISWWS"], &["WIS", "IWGS"]),
            ("c5", &["WISG", "IWSGG"], &["WIS", "WWSG"]),
            ("f1", &["01C", "10B"], &["01C10B"]),
            ("f2", &["01B01C", "01C"], &["01C10B", "11B"]),
            ("f3", &["00B11B", "10B"], &["00C", "10B01C"]),
            ("f4", &["00C", "01B10C00C"], &["10C", "00C01B"]),
            ("f5", &["01C", "11C10B10B"], &["10B", "01C00B"]),
            ("n1", &["WISG"], &["WIS", "GSIW1"]),
            ("n2", &["WW", "SG"], &["W", "WIS"]),
            ("n3", &["SIW", "WIS"], &["WIW", "WISG"]),
            ("n4", &["SS", "WI"], &["WG", "W"]),
            ("n5", &["GSIW", "WSIG"], &["WIGS"]),
        ];
        for (id, pos, neg) in cases {
            let t = Task::get(id).unwrap();
            for s in *pos {
                assert!(t.label(s), "{id} should accept {s}");
            }
            for s in *neg {
                assert!(!t.label(s), "{id} should reject {s}");
            }
        }
    }

    #[test]
    fn unknown_task_lists_the_known() {
        match Task::get("x1") {
            Err(EnvError::UnknownTask { id, known }) => {
                assert_eq!(id, "x1");
                assert!(known.starts_with("c1, c2"));
            }
            other => panic!("{other:?}"),
        }
    }
}
