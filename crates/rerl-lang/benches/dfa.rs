//! Compilation and matching speed of [`rerl_lang::Dfa`]: compiling the paper's regexes, and
//! matching every string of length 12 over {0, 1} (4096 strings) against the no9 regex.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rerl_lang::{Alphabet, Regex};

/// The published regex of alpharegex problem no9 (issue 2), and Table 3 task c2.
const NO9: &str = "(0+1)*1(0+1)(0+1)(0+1)(0+1)";
const C2: &str = "(W|I)G*(W|S)";

fn strings(len: u32) -> Vec<String> {
    (0..1u32 << len)
        .map(|bits| {
            (0..len)
                .map(|i| if bits >> i & 1 == 1 { '1' } else { '0' })
                .collect()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let binary = Alphabet::new("01").expect("alphabet");
    let crafting = Alphabet::new("WISG").expect("alphabet");
    let no9 = Regex::parse(NO9, &binary).expect("no9 parses");
    let c2 = Regex::parse(C2, &crafting).expect("c2 parses");

    let mut group = c.benchmark_group("compile");
    group.bench_function("c2", |b| b.iter(|| c2.compile(&crafting).expect("compiles")));
    group.bench_function("no9", |b| b.iter(|| no9.compile(&binary).expect("compiles")));
    group.finish();

    let dfa = no9.compile(&binary).expect("compiles");
    let inputs = strings(12);
    let mut group = c.benchmark_group("match");
    group.throughput(Throughput::Elements(inputs.len() as u64));
    group.bench_function("no9_dfa_4096_strings", |b| {
        b.iter(|| inputs.iter().filter(|s| dfa.is_match(s)).count())
    });
    group.bench_function("no9_naive_4096_strings", |b| {
        b.iter(|| inputs.iter().filter(|s| no9.matches_naive(s)).count())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
