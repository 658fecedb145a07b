//! Tiny LSTM-LM and LSTM-CLS models trained with fixed seeds, their scores and training losses
//! pinned bit for bit. The committed experiment records were computed by this code, so a
//! restructuring of the LSTMs must leave every number exactly as it was.
//!
//! Provenance: values printed by the pre-refactor implementation at commit 53612f5 (`LstmLm`
//! and `LstmCls` still two structs over `net::Core`), by this file's own assertion messages, which
//! print the actual bits:
//! `cargo test -p rerl-baselines --test golden_lstm` with the expected arrays empty.

use rerl_baselines::{Head, Lstm, LstmClsConfig, LstmConfig, LstmLmConfig};
use rerl_lang::Alphabet;
use rerl_reward::{Labelled, RewardModel};

fn data() -> Vec<Labelled> {
    [
        ("WISG", true),
        ("IWSG", true),
        ("IISGG", true),
        ("WSG", false),
        ("GW", false),
        ("SS", false),
    ]
    .iter()
    .map(|&(t, l)| Labelled::new(t, l))
    .collect()
}

/// Probes: seen, unseen, empty, longer than any demonstration.
const PROBES: [&str; 6] = ["WISG", "GW", "", "IWSGG", "SWIG", "GGGGSSSIIIWW"];

/// What a golden run records: score bits of `PROBES` after `fit`, after `refit` on one more
/// demonstration, and the loss bits of a second model (given alphabet, another seed) trained by
/// `train`.
#[derive(Debug, PartialEq)]
struct Bits {
    fitted: Vec<u64>,
    refitted: Vec<u64>,
    losses: Vec<u32>,
}

fn more() -> Vec<Labelled> {
    let mut more = data();
    more.push(Labelled::new("WIS", false));
    more
}

/// One golden run of either head: `config` fitted, refitted on one more demonstration, then a
/// second model (seed 5, given alphabet) trained for 8 iterations.
fn run<H: Head>(config: LstmConfig<H>) -> Bits {
    let mut model = Lstm::new(config);
    model.fit(&data()).expect("fit");
    let fitted = PROBES.map(|p| model.score(p).expect("score").to_bits()).to_vec();
    model.refit(&more()).expect("refit");
    assert_eq!(model.iterations(), 50);
    let refitted = PROBES.map(|p| model.score(p).expect("score").to_bits()).to_vec();
    let alphabet = Alphabet::new("GISW").expect("alphabet");
    let mut other = Lstm::with_alphabet(
        LstmConfig::<H> {
            seed: 5,
            ..LstmConfig::default()
        },
        alphabet,
    );
    let losses = other.train(&data(), 8).expect("train");
    Bits {
        fitted,
        refitted,
        losses: losses.iter().map(|l| l.to_bits()).collect(),
    }
}

fn lm_run() -> Bits {
    run(LstmLmConfig {
        hidden: 4,
        iterations: 40,
        refit_iterations: 10,
        seed: 11,
        ..LstmLmConfig::default()
    })
}

fn cls_run() -> Bits {
    let mut config = LstmClsConfig {
        hidden: 4,
        iterations: 40,
        refit_iterations: 10,
        seed: 11,
        ..LstmClsConfig::default()
    };
    // Larger than the paper's 0.001 so that 40 iterations move the scores visibly.
    config.sgd.learning_rate = 0.05;
    run(config)
}

const LM: Golden = (
    &[
        0xbf9f25c000000000,
        0x3f7d208000000000,
        0x3f558f0000000000,
        0xbf9d098000000000,
        0x3f9d42c000000000,
        0xbf43500000000000,
    ],
    &[
        0xbf9eee8000000000,
        0x3f70c10000000000,
        0x3f66a50000000000,
        0xbf989a0000000000,
        0x3f9bdd4000000000,
        0xbf74c00000000000,
    ],
    &[
        0x3fd2473a, 0x3fd23cec, 0x3fd2296a, 0x3fd20dca, 0x3fd1eb08, 0x3fd1c21c, 0x3fd193e8, 0x3fd16138,
    ],
);

const CLS: Golden = (
    &[
        0x3fe21f5d20000000,
        0x3fdc0cdb60000000,
        0x3fde6e7820000000,
        0x3fe481cf00000000,
        0x3fdc0d4020000000,
        0x3fd8f42e20000000,
    ],
    &[
        0x3fdc6b1900000000,
        0x3fd03f1400000000,
        0x3fd9d87a00000000,
        0x3fe3e74ac0000000,
        0x3fcf48fdc0000000,
        0x3fc8cdbe80000000,
    ],
    &[
        0x3f30719b, 0x3f30709a, 0x3f306eb0, 0x3f306bf7, 0x3f306882, 0x3f306467, 0x3f305fb4, 0x3f305a7e,
    ],
);

/// Pinned bits: score bits after `fit`, after `refit`, loss bits of `train`.
type Golden = (&'static [u64], &'static [u64], &'static [u32]);

fn expected((fitted, refitted, losses): Golden) -> Bits {
    Bits {
        fitted: fitted.to_vec(),
        refitted: refitted.to_vec(),
        losses: losses.to_vec(),
    }
}

#[test]
fn lstm_lm_scores_and_losses_are_bit_identical() {
    let actual = lm_run();
    assert_eq!(actual, expected(LM), "actual bits: {actual:#x?}");
}

#[test]
fn lstm_cls_scores_and_losses_are_bit_identical() {
    let actual = cls_run();
    assert_eq!(actual, expected(CLS), "actual bits: {actual:#x?}");
}
