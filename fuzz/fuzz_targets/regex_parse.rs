//! Fuzz target `regex_parse`: see `rerl_fuzz::regex_parse` for what it feeds and what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rerl_fuzz::regex_parse(data));
