//! Criterion bench of `synthesize` on small generated problems (and, with `RERL_BENCHMARKS` set,
//! on a few AlphaRegex problems). The full tables come from `cargo xtask bench synth DIR`.

use criterion::{criterion_group, criterion_main, Criterion};
use rerl_lang::CostModel;
use rerl_synth::{parse_examples, synthesize, Examples, SynthOptions};

/// Every binary string up to `len`, labelled by `keep`.
fn generated(len: usize, keep: impl Fn(&str) -> bool) -> Examples {
    let mut all = vec![String::new()];
    let mut last = vec![String::new()];
    for _ in 0..len {
        last = last
            .iter()
            .flat_map(|s| [format!("{s}0"), format!("{s}1")])
            .collect();
        all.extend(last.iter().cloned());
    }
    let (pos, neg) = all.into_iter().partition(|s| keep(s));
    Examples::from_strings(pos, neg).expect("generated examples are consistent")
}

fn bench(c: &mut Criterion) {
    let mut problems: Vec<(String, Examples)> = vec![
        (
            "even_zeros_len5".into(),
            generated(5, |s| s.matches('0').count() % 2 == 0),
        ),
        ("ends_01_len5".into(), generated(5, |s| s.ends_with("01"))),
        ("no_00_len6".into(), generated(6, |s| !s.contains("00"))),
    ];
    if let Some(dir) = std::env::var_os("RERL_BENCHMARKS") {
        let dir = std::path::PathBuf::from(dir).join("alpharegex");
        for name in [
            "no8_even_zeros",
            "no12_n_is_ge_3_m_is_even",
            "no16_not_end_with_01",
        ] {
            let path = dir.join(format!("{name}.txt"));
            if let Ok(text) = std::fs::read_to_string(&path) {
                let ex = parse_examples(&text, None, None).expect("benchmark file parses");
                problems.push((name.into(), ex));
            }
        }
    }
    for (model_name, model) in [("table2", CostModel::table2()), ("table4", CostModel::table4())] {
        let options = SynthOptions::new(model);
        for (name, ex) in &problems {
            c.bench_function(&format!("synth/{model_name}/{name}"), |b| {
                b.iter(|| synthesize(ex, &options).expect("valid input"))
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
