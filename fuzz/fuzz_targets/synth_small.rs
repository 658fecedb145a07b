//! Fuzz target `synth_small`: see `rerl_fuzz::synth_small` for what it feeds and what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rerl_fuzz::synth_small(data));
