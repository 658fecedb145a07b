//! # rerl-baselines: the models RERL is compared with
//!
//! LSTM-LM and LSTM-CLS on candle, and the bandit classifiers.
//!
//! **Architecture Invariant:** candle lives here and nowhere else.
