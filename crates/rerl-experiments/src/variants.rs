//! Sensitivity variants (`experiments/sensitivity.toml`): the spec files of a sweep, each one
//! differing from its figure's `paper.toml` in one choice the paper leaves open.
//!
//! ```
//! use rerl_experiments::variants::VariantList;
//! let text = r#"
//! [[variants]]
//! spec = "fig2/rerl-k3.toml"
//! choice = "RERL"
//! reading = "K = 3"
//! "#;
//! let list = VariantList::parse(text, std::path::Path::new("experiments/sensitivity.toml"))?;
//! assert_eq!(list.specs(), [std::path::PathBuf::from("experiments/fig2/rerl-k3.toml")]);
//! # Ok::<(), rerl_experiments::ExperimentError>(())
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::check::{Invalid, SpecProblem};
use crate::{ExperimentError, Result};

/// One variant: its spec file and what it changes.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// The spec file, relative to the list's folder.
    pub spec: PathBuf,
    /// What the choice is about ("crafting world", "RERL", ...).
    pub choice: String,
    /// The reading this variant takes.
    pub reading: String,
    /// For a combination of two choices: the single-choice variants it combines (relative to
    /// the list's folder, each listed too); empty for a single choice.
    #[serde(default)]
    pub combines: Vec<PathBuf>,
}

/// A written conclusion about one claim: the measured cause behind its verdicts, which the
/// report prints under the claim's table.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conclusion {
    /// The claim's title in the report (`fig2 crafting`, `fig5`, ...).
    pub claim: String,
    /// The paragraph (Markdown).
    pub text: String,
}

/// The thresholds of the report's verdicts (`[rules]` of the list file; each absent key keeps
/// the value below, which the report's rules have always stated).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rules {
    /// A claim about most of its cases (figures 2, 3, 4 and 7) holds when RERL wins more than
    /// this share of them (default 1/2)...
    pub most_holds: f64,
    /// ... and holds partly when it wins at least this share (default 1/3).
    pub most_partly: f64,
    /// A claim about every case (figures 5 and 6) holds when RERL wins all of them, and partly
    /// when it wins more than this share (default 1/2).
    pub every_partly: f64,
    /// Figure 3's claim: RERL with this many times K x `demos_per_k` demonstrations per class
    /// (default 1)...
    pub rerl_data: usize,
    /// ... against both LSTMs with this many times (default 2: "a double amount").
    pub lstm_data: usize,
}

impl Default for Rules {
    fn default() -> Rules {
        Rules {
            most_holds: 0.5,
            most_partly: 1.0 / 3.0,
            every_partly: 0.5,
            rerl_data: 1,
            lstm_data: 2,
        }
    }
}

/// A sensitivity sweep: its variants in order.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantList {
    /// The list file.
    pub path: PathBuf,
    /// The variants.
    pub variants: Vec<Variant>,
    /// The written conclusions, by claim.
    pub conclusions: Vec<Conclusion>,
    /// The verdicts' thresholds.
    pub rules: Rules,
    /// How the report's intervals are drawn (`[bootstrap]`; defaults where absent).
    pub bootstrap: crate::sensitivity::BootstrapSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    variants: Vec<Variant>,
    #[serde(default)]
    conclusions: Vec<Conclusion>,
    #[serde(default)]
    rules: Rules,
    #[serde(default)]
    bootstrap: crate::sensitivity::BootstrapSpec,
}

impl VariantList {
    /// Reads a list file; an unknown key, a missing one or a spec named twice is an error
    /// naming the file.
    pub fn read(path: &Path) -> Result<VariantList> {
        let text = std::fs::read_to_string(path).map_err(ExperimentError::io(path))?;
        VariantList::parse(&text, path)
    }

    /// Parses the text of the list file `path`.
    pub fn parse(text: &str, path: &Path) -> Result<VariantList> {
        let raw: Raw = crate::spec::read_toml(text, path)?;
        for (i, v) in raw.variants.iter().enumerate() {
            if raw.variants[..i].iter().any(|w| w.spec == v.spec) {
                return Err(ExperimentError::spec(
                    path,
                    Invalid::at(
                        "variants.spec",
                        SpecProblem::SpecListedTwice(v.spec.display().to_string()),
                    ),
                ));
            }
        }
        for (i, v) in raw.variants.iter().enumerate() {
            for c in &v.combines {
                if !raw.variants.iter().any(|w| w.spec == *c && w.combines.is_empty()) {
                    return Err(ExperimentError::spec(
                        path,
                        Invalid::at(
                            format!("variants[{i}].combines"),
                            SpecProblem::NotCombinable {
                                variant: v.spec.display().to_string(),
                                combined: c.display().to_string(),
                            },
                        ),
                    ));
                }
            }
        }
        crate::check::positive("bootstrap.replicates", raw.bootstrap.replicates)
            .map_err(|invalid| ExperimentError::spec(path, invalid))?;
        Ok(VariantList {
            path: path.to_path_buf(),
            variants: raw.variants,
            conclusions: raw.conclusions,
            rules: raw.rules,
            bootstrap: raw.bootstrap,
        })
    }

    /// The spec files, resolved against the list's folder.
    pub fn specs(&self) -> Vec<PathBuf> {
        let dir = self.path.parent().unwrap_or_else(|| Path::new(""));
        self.variants.iter().map(|v| dir.join(&v.spec)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_combination_must_name_listed_single_choices() {
        let text = "[[variants]]\nspec = \"fig7/a.toml\"\nchoice = \"x\"\nreading = \"a\"\n\n\
                    [[variants]]\nspec = \"fig7/a+b.toml\"\nchoice = \"x\"\nreading = \"a and b\"\n\
                    combines = [\"fig7/a.toml\", \"fig7/b.toml\"]\n";
        let e = VariantList::parse(text, Path::new("list.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("fig7/b.toml") && e.contains("list.toml"), "{e}");
        let ok = text.replace(", \"fig7/b.toml\"", "");
        assert_eq!(
            VariantList::parse(&ok, Path::new("list.toml")).unwrap().variants[1]
                .combines
                .len(),
            1
        );
    }
}
