//! Workspace-level tests live in `tests/*.rs` beside this file: repository rules (the layer
//! table) and the `rerl` CLI end to end.
