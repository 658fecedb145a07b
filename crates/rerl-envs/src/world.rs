//! Either gridworld, by name ([`WorldKind`]) and as a value ([`World`]).

use rerl_lang::Alphabet;
use serde::{Deserialize, Serialize};

use crate::collection::{collection_alphabet, Collection, CollectionOptions};
use crate::crafting::{crafting_alphabet, Crafting, CraftingOptions};
use crate::error::EnvError;
use crate::grid::{Grid, ObjectKind};
use crate::gridworld::GridWorld;

/// The two gridworlds of section 3.1, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WorldKind {
    /// The crafting world.
    Crafting,
    /// Featured object collection.
    Collection,
}

impl WorldKind {
    /// The world's alphabet.
    pub fn alphabet(self) -> Alphabet {
        match self {
            WorldKind::Crafting => crafting_alphabet(),
            WorldKind::Collection => collection_alphabet(),
        }
    }

    /// The lowercase name: `crafting` or `collection`.
    pub fn name(self) -> &'static str {
        match self {
            WorldKind::Crafting => "crafting",
            WorldKind::Collection => "collection",
        }
    }
}

impl std::fmt::Display for WorldKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for WorldKind {
    type Err = EnvError;

    fn from_str(name: &str) -> Result<WorldKind, EnvError> {
        match name {
            "crafting" => Ok(WorldKind::Crafting),
            "collection" => Ok(WorldKind::Collection),
            _ => Err(EnvError::UnknownWorld {
                name: name.to_string(),
            }),
        }
    }
}

/// The options of both worlds, as a protocol file gives them (every field may be left out:
/// `Default` is this crate's reading of the paper, the one the committed records used).
///
/// ```
/// let o: rerl_envs::WorldOptions = serde_json::from_str(r#"{"crafting": {"station_visits": 1}}"#)?;
/// assert_eq!(o.crafting.station_visits, 1);
/// assert_eq!(o.collection, rerl_envs::CollectionOptions::default());
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldOptions {
    /// The crafting world's.
    pub crafting: CraftingOptions,
    /// The collection world's.
    pub collection: CollectionOptions,
}

/// An environment of either gridworld.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum World {
    /// A crafting environment.
    Crafting(Crafting),
    /// A featured object collection environment.
    Collection(Collection),
}

impl World {
    /// The environment of `seed` in world `kind`, sampled as appendix B.2 says.
    pub fn sample(kind: WorldKind, seed: u64) -> Result<World, EnvError> {
        World::sample_with(kind, seed, &WorldOptions::default())
    }

    /// The environment of `seed` in world `kind` under `options` (the world's own part of them).
    pub fn sample_with(kind: WorldKind, seed: u64, options: &WorldOptions) -> Result<World, EnvError> {
        Ok(match kind {
            WorldKind::Crafting => World::Crafting(Crafting::sample_with(seed, &options.crafting)?),
            WorldKind::Collection => World::Collection(Collection::sample_with(seed, &options.collection)?),
        })
    }

    /// Which world this is.
    pub fn kind(&self) -> WorldKind {
        match self {
            World::Crafting(_) => WorldKind::Crafting,
            World::Collection(_) => WorldKind::Collection,
        }
    }

    fn inner(&self) -> &dyn GridWorld {
        match self {
            World::Crafting(w) => w,
            World::Collection(w) => w,
        }
    }
}

impl GridWorld for World {
    fn alphabet(&self) -> Alphabet {
        self.inner().alphabet()
    }

    fn grid(&self) -> &Grid {
        self.inner().grid()
    }

    fn tokens(&self, trajectory: &str) -> Result<Vec<ObjectKind>, EnvError> {
        self.inner().tokens(trajectory)
    }

    fn trajectories(&self) -> Vec<String> {
        self.inner().trajectories()
    }

    fn trajectory_count(&self) -> u128 {
        self.inner().trajectory_count()
    }
}
