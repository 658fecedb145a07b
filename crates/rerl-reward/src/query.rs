//! Query proposal for the interactive setting (appendix B.5).

use std::collections::HashSet;

use rand::Rng;

use crate::{RewardError, RewardModel, ScoreKind};

/// Proposes up to `w` trajectories of `candidates` (an environment's trajectories) that are not in
/// `exclude` (the training set), drawn without replacement with probability proportional to the
/// model's score. Unbounded scores (for example LSTM-LM's log-likelihood ratio) are first mapped
/// through a sigmoid. When every remaining candidate has weight 0 (RERL with K = 1 rejects them
/// all), the rest are drawn uniformly, so a query is never wasted. Fewer than `w` candidates: all
/// of them are returned. Same `rng` state, same proposals.
pub fn propose_queries<R: Rng + ?Sized>(
    model: &dyn RewardModel,
    candidates: &[String],
    exclude: &HashSet<String>,
    w: usize,
    rng: &mut R,
) -> Result<Vec<String>, RewardError> {
    let mut seen = HashSet::new();
    let pool: Vec<&String> = candidates
        .iter()
        .filter(|c| !exclude.contains(*c) && seen.insert(c.as_str()))
        .collect();
    let refs: Vec<&str> = pool.iter().map(|s| s.as_str()).collect();
    let scores = model.score_all(&refs)?;
    let mut weights: Vec<f64> = scores
        .into_iter()
        .map(|s| match model.score_kind() {
            ScoreKind::Probability => s,
            ScoreKind::Unbounded => 1.0 / (1.0 + (-s).exp()),
        })
        .map(|s| if s.is_finite() && s > 0.0 { s } else { 0.0 })
        .collect();
    let mut remaining: Vec<usize> = (0..pool.len()).collect();
    let mut out = Vec::with_capacity(w.min(pool.len()));
    while out.len() < w && !remaining.is_empty() {
        let total: f64 = remaining.iter().map(|&i| weights[i]).sum();
        let pick = if total > 0.0 {
            let mut x = rng.random::<f64>() * total;
            let mut chosen = *remaining.last().expect("non-empty");
            for &i in &remaining {
                if weights[i] <= 0.0 {
                    continue;
                }
                if x < weights[i] {
                    chosen = i;
                    break;
                }
                x -= weights[i];
            }
            // Guard against rounding picking a zero-weight tail element.
            if weights[chosen] <= 0.0 {
                chosen = *remaining
                    .iter()
                    .rev()
                    .find(|&&i| weights[i] > 0.0)
                    .expect("positive total");
            }
            chosen
        } else {
            remaining[rng.random_range(0..remaining.len())]
        };
        remaining.retain(|&i| i != pick);
        weights[pick] = 0.0;
        out.push(pool[pick].clone());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Labelled;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Scores a trajectory by its length (unbounded) or by whether it starts with `W`.
    struct Toy(ScoreKind);

    impl RewardModel for Toy {
        fn name(&self) -> String {
            "toy".into()
        }
        fn fit(&mut self, _: &[Labelled]) -> Result<(), RewardError> {
            Ok(())
        }
        fn score(&self, t: &str) -> Result<f64, RewardError> {
            Ok(match self.0 {
                ScoreKind::Probability => f64::from(u8::from(t.starts_with('W'))),
                ScoreKind::Unbounded => t.len() as f64 - 3.0,
            })
        }
        fn score_kind(&self) -> ScoreKind {
            self.0
        }
    }

    fn candidates() -> Vec<String> {
        ["W", "WI", "WIS", "I", "IS", "S", "SG", "G"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// `n` queries of a toy model of `kind` among the candidates, none excluded.
    fn toy_queries(kind: ScoreKind, n: usize, rng: &mut ChaCha8Rng) -> Vec<String> {
        propose_queries(&Toy(kind), &candidates(), &HashSet::new(), n, rng).unwrap()
    }

    #[test]
    fn never_proposes_training_strings_or_duplicates() {
        let exclude: HashSet<String> = ["WI".to_string(), "S".to_string()].into();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let q = propose_queries(&Toy(ScoreKind::Unbounded), &candidates(), &exclude, 6, &mut rng).unwrap();
        assert_eq!(q.len(), 6);
        let set: HashSet<&String> = q.iter().collect();
        assert_eq!(set.len(), 6);
        assert!(q.iter().all(|s| !exclude.contains(s)));
    }

    #[test]
    fn zero_scores_are_never_drawn_while_positive_ones_remain() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let q = toy_queries(ScoreKind::Probability, 3, &mut rng);
        let mut sorted = q.clone();
        sorted.sort();
        assert_eq!(sorted, vec!["W", "WI", "WIS"]);
        // With more queries than positive candidates, the rest are drawn uniformly.
        let q = toy_queries(ScoreKind::Probability, 5, &mut rng);
        assert_eq!(q.len(), 5);
    }

    #[test]
    fn seeded_and_proportional() {
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            toy_queries(ScoreKind::Unbounded, 2, &mut rng)
        };
        assert_eq!(run(3), run(3));
        // The longest candidate (sigmoid(0) = 0.5) is drawn first far more often than "W"
        // (sigmoid(-2) = 0.12).
        let (mut long, mut short) = (0, 0);
        for seed in 0..400 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let q = toy_queries(ScoreKind::Unbounded, 1, &mut rng);
            long += usize::from(q[0] == "WIS");
            short += usize::from(q[0] == "W");
        }
        assert!(long > 2 * short, "long {long} short {short}");
    }
}
