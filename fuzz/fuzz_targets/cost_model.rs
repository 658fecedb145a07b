//! Fuzz target `cost_model`: see `rerl_fuzz::cost_model` for what it feeds and what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rerl_fuzz::cost_model(data));
