//! (Owned by the issue that builds it.)

/// Options.
#[derive(clap::Args)]
pub struct OvercookedArgs {}

/// Runs the command.
pub fn overcooked(_args: OvercookedArgs) -> anyhow::Result<()> {
    anyhow::bail!("not built yet")
}
