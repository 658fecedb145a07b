//! `rerl env`: draw a gridworld environment, list its trajectories, list the tasks.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use rerl_envs::{render, Collection, Counts, Crafting, Features, GridWorld, World, WorldKind, TASKS};

/// Most trajectories `rerl env trajectories` lists (the largest paper environment has 7364).
const MAX_LISTED: u128 = 2_000_000;

/// Arguments of `rerl env`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: EnvCommand,
}

/// The `rerl env` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum EnvCommand {
    /// Draw an environment (ASCII on stdout, optionally a PNG), optionally with a route.
    #[command(after_help = "Examples:\n  \
        rerl env show --world crafting --seed 3\n  \
        rerl env show --world crafting --seed 3 --route ISWS --png crafting.png\n  \
        rerl env show --world collection --seed 1 --objects 01C,01C,10B")]
    Show(ShowArgs),
    /// List every trajectory of an environment: the count first, then one per line.
    #[command(after_help = "Examples:\n  \
        rerl env trajectories --world collection --seed 1\n  \
        rerl env trajectories --world crafting --seed 0 --counts W=1,I=1,G=1 --json")]
    Trajectories(TrajectoriesArgs),
    /// List the tasks of Tables 3 and 5 (id, world, regex, description).
    Tasks(TasksArgs),
}

/// Which environment: a world and a seed, with optionally fixed objects.
#[derive(Debug, clap::Args)]
pub struct EnvSpec {
    /// The world: crafting or collection.
    #[arg(long, value_parser = world_kind)]
    pub world: WorldKind,
    /// The seed of the layout (and of the objects, unless fixed).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Crafting: fix the object counts instead of sampling them, as W=2,I=1,G=2.
    #[arg(long, value_parser = counts)]
    pub counts: Option<Counts>,
    /// Collection: fix the objects instead of sampling them, as 3-character codes 01C,01C,10B
    /// (size 0 large/1 small, colour 0 red/1 blue, shape B ball/C cube).
    #[arg(long, value_parser = objects)]
    pub objects: Option<ObjectList>,
    /// Crafting: most station visits per trajectory.
    #[arg(long, default_value_t = rerl_envs::DEFAULT_STATION_VISITS)]
    pub station_visits: usize,
}

/// Arguments of `rerl env show`.
#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    #[command(flatten)]
    pub env: EnvSpec,
    /// Also plan and draw the shortest route of this trajectory.
    #[arg(long)]
    pub route: Option<String>,
    /// Also write the picture as a PNG file.
    #[arg(long)]
    pub png: Option<PathBuf>,
}

/// Arguments of `rerl env trajectories`.
#[derive(Debug, clap::Args)]
pub struct TrajectoriesArgs {
    #[command(flatten)]
    pub env: EnvSpec,
    /// Print one JSON object instead of lines.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rerl env tasks`.
#[derive(Debug, clap::Args)]
pub struct TasksArgs {
    /// Print JSON Lines instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn world_kind(s: &str) -> Result<WorldKind, String> {
    s.parse().map_err(|e: rerl_envs::EnvError| e.to_string())
}

fn counts(s: &str) -> Result<Counts, String> {
    Counts::parse(s).map_err(|e| e.to_string())
}

/// The value of `--objects`: one argument holding a comma-separated list.
#[derive(Debug, Clone)]
pub struct ObjectList(pub Vec<Features>);

fn objects(s: &str) -> Result<ObjectList, String> {
    Collection::parse_objects(s)
        .map(ObjectList)
        .map_err(|e| e.to_string())
}

/// Runs `rerl env`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    match &args.command {
        EnvCommand::Show(a) => show(a),
        EnvCommand::Trajectories(a) => trajectories(a),
        EnvCommand::Tasks(a) => tasks(a),
    }
}

impl EnvSpec {
    pub(crate) fn build(&self) -> anyhow::Result<World> {
        let world = match (self.world, &self.counts, &self.objects) {
            (WorldKind::Crafting, _, Some(_)) => {
                bail!("--objects is for the collection world; crafting takes --counts W=..,I=..,G=..")
            }
            (WorldKind::Collection, Some(_), _) => {
                bail!("--counts is for the crafting world; collection takes --objects CODE,CODE,..")
            }
            (WorldKind::Crafting, counts, None) => {
                let env = match counts {
                    Some(c) => Crafting::with_counts(c.wood, c.iron, c.gem, self.seed),
                    None => Crafting::sample(self.seed),
                };
                World::Crafting(env?.with_station_visits(self.station_visits))
            }
            (WorldKind::Collection, None, objects) => World::Collection(match objects {
                Some(ObjectList(items)) => {
                    let codes: Vec<String> = items.iter().map(|f| f.code()).collect();
                    Collection::with_objects(&codes, self.seed)?
                }
                None => Collection::sample(self.seed)?,
            }),
        };
        Ok(world)
    }

    /// One line naming the environment: its world, seed and objects.
    pub(crate) fn describe(&self, world: &World) -> String {
        let objects = match world {
            World::Crafting(c) => format!("{} and one station", c.counts()),
            World::Collection(c) => {
                let codes: Vec<String> = c.items().iter().map(|f| f.code()).collect();
                codes.join(",")
            }
        };
        format!("{}, seed {}: {objects}", world.kind(), self.seed)
    }
}

fn show(args: &ShowArgs) -> anyhow::Result<ExitCode> {
    let world = args.env.build()?;
    let route = match &args.route {
        Some(t) => Some(world.route(t).with_context(|| format!("route {t:?}"))?),
        None => None,
    };
    let mut title = format!(
        "{}; {} trajectories",
        args.env.describe(&world),
        world.trajectory_count()
    );
    if let (Some(t), Some(r)) = (&args.route, &route) {
        title.push_str(&format!("; route {t}, {} steps", r.steps()));
    }
    println!("{title}");
    print!("{}", render::ascii(world.grid(), route.as_ref()));
    if let Some(path) = &args.png {
        render::png(world.grid(), route.as_ref(), &title, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn trajectories(args: &TrajectoriesArgs) -> anyhow::Result<ExitCode> {
    let world = args.env.build()?;
    let count = world.trajectory_count();
    if count > MAX_LISTED {
        bail!(
            "{} has {count} trajectories, more than the {MAX_LISTED} this command lists",
            args.env.describe(&world)
        );
    }
    let all = world.trajectories();
    if args.json {
        let value = serde_json::json!({
            "world": world.kind(),
            "seed": args.env.seed,
            "environment": args.env.describe(&world),
            "count": all.len(),
            "trajectories": all,
        });
        println!("{value}");
    } else {
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        let written = writeln!(out, "{}", all.len())
            .and_then(|()| all.iter().try_for_each(|t| writeln!(out, "{t}")))
            .and_then(|()| out.flush());
        match written {
            // A closed pipe (`| head`) is the reader's choice, not an error.
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                return Err(e).context("writing trajectories")
            }
            _ => {}
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn tasks(args: &TasksArgs) -> anyhow::Result<ExitCode> {
    for t in &TASKS {
        if args.json {
            let value = serde_json::json!({
                "id": t.id,
                "world": t.world,
                "set": t.set,
                "regex": t.regex,
                "description": t.description,
            });
            println!("{value}");
        } else {
            println!("{:<3} {:<10} {:<24} {}", t.id, t.world, t.regex, t.description);
        }
    }
    Ok(ExitCode::SUCCESS)
}
