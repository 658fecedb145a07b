//! # rerl-eval: metrics
//!
//! Precision-recall curves and their areas, ROC-AUC, confidence intervals and windowed regret.
//!
//! **Architecture Invariant:** no I/O, no dependency on another rerl crate.
