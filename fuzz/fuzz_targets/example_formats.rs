//! Fuzz target `example_formats`: see `rerl_fuzz::example_formats` for what it feeds and what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rerl_fuzz::example_formats(data));
