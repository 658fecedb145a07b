//! `rerl cost`: the cost of a regex, optionally node by node.

use std::process::ExitCode;

use anyhow::Context;
use rerl_lang::{Cost, CostModel, Regex};

use crate::input::{self, COST_HELP};

/// Arguments of `rerl cost`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The cost of a regex is the sum of its node prices; an n-ary union or \
    concatenation of k parts costs k-1 operators.\n\n\
    Examples:\n  \
    rerl cost '(0?1)*'\n  \
    rerl cost --cost table4 --explain '(W|I)G*(W|S)'\n  \
    rerl cost --cost symbol=1,concat=0,union=1,star=1,option=1,epsilon=1 'a*b'"
)]
pub struct Args {
    /// The regex, in the paper's notation.
    pub regex: String,
    #[arg(long, default_value = "table2", value_parser = input::cost_model, help = COST_HELP)]
    pub cost: CostModel,
    /// Show every node with its own price and the total of its subtree.
    #[arg(long)]
    pub explain: bool,
}

/// Runs `rerl cost`.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let regex = Regex::parse_any(&args.regex).with_context(|| format!("regex {:?}", args.regex))?;
    if args.explain {
        let mut rows = Vec::new();
        explain(&regex, &args.cost, 0, &mut rows);
        let width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
        for (node, total, own) in rows {
            let pad = width - node.chars().count();
            println!("{node}{:pad$}  {total:>5}  {own}", "");
        }
    } else {
        println!("{}", args.cost.cost(&regex));
    }
    Ok(ExitCode::SUCCESS)
}

/// One row per node, in preorder: (indented subexpression, subtree total, the node's own price).
fn explain(regex: &Regex, model: &CostModel, depth: usize, rows: &mut Vec<(String, Cost, String)>) {
    let joins = |v: &[Regex]| v.len().saturating_sub(1) as Cost;
    let own = match regex {
        Regex::Empty => format!("empty {}", model.empty),
        Regex::Epsilon => format!("epsilon {}", model.epsilon),
        Regex::Symbol(_) => format!("symbol {}", model.symbol),
        Regex::Concat(v) => format!("concat {} x {}", joins(v), model.concat),
        Regex::Union(v) => format!("union {} x {}", joins(v), model.union),
        Regex::Star(_) => format!("star {}", model.star),
        Regex::Option(_) => format!("option {}", model.option),
    };
    rows.push((format!("{}{regex}", "  ".repeat(depth)), model.cost(regex), own));
    match regex {
        Regex::Concat(v) | Regex::Union(v) => v.iter().for_each(|e| explain(e, model, depth + 1, rows)),
        Regex::Star(e) | Regex::Option(e) => explain(e, model, depth + 1, rows),
        Regex::Empty | Regex::Epsilon | Regex::Symbol(_) => {}
    }
}
