//! # rerl-synth: exact minimal-cost regex synthesis
//!
//! Given positive and negative example strings ([`Examples`]) and a
//! [`CostModel`](rerl_lang::CostModel), find a regex of *minimal* total cost that accepts every
//! positive and rejects every negative, or the K cheapest such regexes that are pairwise distinct
//! on a universe of strings.
//!
//! Primary items: [`Examples`] (validated input), [`SynthOptions`] (cost model, [`Limits`],
//! top-K, extra universe strings, noise tolerance, an [`OnProgress`] closure that receives each
//! [`Progress`]), [`synthesize`], and its [`Outcome`] ([`Solution`]s cheapest first, a
//! [`StopReason`], [`Stats`]). Running out of a limit is an outcome, not an error.
//!
//! ```
//! use rerl_lang::{CostModel, Regex};
//! use rerl_synth::{synthesize, Examples, StopReason, SynthOptions};
//! let ex = Examples::from_strings(
//!     vec!["".into(), "ab".into(), "abab".into()],
//!     vec!["a".into(), "b".into(), "ba".into(), "aba".into()],
//! )?;
//! let mut opts = SynthOptions::new(CostModel::table4());
//! opts.top_k = 3;
//! let out = synthesize(&ex, &opts)?;
//! // On the infix closure only "bab" is free, so just two consistent languages exist there.
//! assert_eq!(out.stop_reason, StopReason::Exhausted);
//! assert_eq!(out.solutions.len(), 2);
//! // (ab)*: 10 + 10 + 5 (concat) + 20 (star)
//! let ab = Regex::star(Regex::concat(vec![Regex::sym('a'), Regex::sym('b')]));
//! assert_eq!(out.solutions[0].regex, ab);
//! assert_eq!(out.solutions[0].cost, 45);
//! assert!(out.solutions.windows(2).all(|w| w[0].cost <= w[1].cost));
//! # Ok::<(), rerl_synth::SynthError>(())
//! ```
//!
//! ## Algorithm
//!
//! Let `U` be the *infix closure* of the examples (and of any [`SynthOptions::universe`]
//! strings): every substring of every string, `ε` included. A language is represented by its
//! restriction to `U`, a bit vector of `|U|` bits (any width: vectors are rows of 64-bit words in
//! one arena). The search enumerates cost levels `c = g, 2g, ...` (`g` the gcd of the node
//! prices) and at each level forms every construction from cheaper stored languages: the leaves
//! (symbols, `ε`, `∅`) of price `c`, `L*` and `L?` of level `c - star` / `c - option`, `L1 | L2`
//! and `L1 L2` of levels summing to `c - union` / `c - concat`. Concatenation and star are
//! table walks: for each `w` in `U` its splits `w = x y` (both parts are in `U`). A hash set keyed
//! by the vector keeps only the first, hence cheapest, construction of each distinct vector, as a
//! back-pointer (operator and child ids) from which the regex tree is rebuilt at the end.
//!
//! **Why the first consistent vector is minimal.** (1) *Restriction is compositional.* For
//! `w` in `U`: `w ∈ L1 L2` iff some split `w = x y` has `x ∈ L1`, `y ∈ L2`, and `x`, `y` are
//! infixes of `w`, so in `U`; `w ∈ L*` iff `w = ε` or `w = x y` with non-empty `x ∈ L` and
//! `y ∈ L*`, again infixes; union and option are pointwise. So the vector of a regex is a
//! function of its children's vectors, and replacing a child by a cheaper regex with the same
//! vector changes neither the parent's vector nor makes it dearer (costs are sums). (2) *Cost
//! order.* By induction on the level, every vector realisable at cost `<= c` is stored with its
//! least cost once level `c` is done: a cheapest regex for it has children of lower cost, whose
//! vectors were stored with their least costs, and the construction from those stored children
//! is enumerated at a level `<= c`. (3) The examples are in `U`, so consistency is a property of
//! the vector. Hence the first level holding a consistent vector is the minimal cost, and the
//! K cheapest consistent vectors (found in level order) are the K cheapest solutions pairwise
//! distinct on `U`; distinct vectors are distinct on `U` by definition. With noise tolerance
//! (`cost + λ · errors`) the same enumeration stops once the level alone reaches the K-th best
//! objective, since errors are never negative.
//!
//! **Speed without losing exactness.** 64 languages are processed at once in bit-sliced form
//! (transposed: one word per universe string, one bit per language), so one word operation is one
//! step of 64 constructions. A level is first *checked*: constructions are computed only on the
//! example strings and tested, nothing stored. It is *built* (computed on all of `U`, deduplicated
//! and stored) only when a later level needs it as a child, that is `d` levels later, `d` the
//! least amount a parent costs over a child; the top levels of a search, which hold most
//! languages, are never stored. Skipped work only ever yields vectors already stored more
//! cheaply (`(L*)*`, `(L?)*`, `L?` when `ε ∈ L`, unions and products whose result is an
//! operand, a product whose left factor is itself a product and a union of two unions: both
//! re-associate at the same cost into a construction that is enumerated) or no
//! solution (checked unions and products whose parts miss a positive prefix or suffix, or take
//! in a negative). The search is exhausted, and stops with [`StopReason::Exhausted`], when
//! no new vector appeared since a level `n` and every level up to what children of level `n`
//! can reach has been built.
//!
//! **Budgeted pruning, for searches too big to store.** When the plain search holds
//! [`SynthOptions::prune_after_bytes`] (256 MiB by default) without a solution, it restarts
//! with a cost budget `B` (a little above the last level it checked) and drops, at the upper
//! levels only, every new vector that no *context* of cost `<= B - h` (a regex with one hole,
//! costed without the hole) makes consistent, `h` the vector's level. This keeps exactness
//! below `B`: in a consistent regex `R` of cost `<= B`, each subterm `S` of cost `s` sits in the
//! context "`R` with a hole for `S`" of cost `cost(R) - s <= B - s`, and consistency of `C[S]`
//! depends on `S` only through its vector; so by induction on `s` every subterm's vector is still
//! stored at its least cost, and `R`'s vector is found at a level `<= cost(R)`. The contexts are
//! enumerated once, exactly, up to a cost `k` (as far as a cap on their number allows, over the
//! stored languages, which at those low levels are complete) and only levels `h >= B - k` are
//! pruned. A context without a star above the hole is affine on the examples (`C[L]` is a
//! fixed set plus one set per string of `L`), kept as that effect and deduplicated; a star
//! context is an affine outer part over `(I(□))*`, tested exactly after cheap necessary tests.
//! If no solution is found within `B`, the budget grows and the search restarts; the first
//! budget that holds the solutions gives them, minimal as before. Each attempt that runs to its
//! budget proves that no solution costs up to it, and a limit that ends a later attempt (which
//! starts over from level 0) keeps that: [`Stats::max_level`] is then the widest such budget if
//! the last attempt completed fewer levels, and with top-K the solutions are the earlier
//! attempt's if the last one found fewer of them. Where a floor under every solution is known (the
//! subset route's last round, below: its answer, least on fewer examples), the budgets below it
//! are skipped, as they could prove only that. Budgeted searches are not used
//! with noise tolerance (but the consistent search that runs first under noise, below, is a
//! noiseless search and uses them).
//!
//! **The universe, and every limit in every phase.** The universe's size is known before it
//! is built: a generalised suffix automaton of the examples (linear in their total length) has
//! one state per class of infixes sharing their end positions, standing for the lengths
//! `len(link) + 1 ..= len`, so it gives the infix count and the number of splits
//! `Σ (|w| + 1)` exactly. The split tables take three 8-byte pairs per split; a search whose
//! estimate is over [`Limits::max_bytes`] stops at once with [`StopReason::Memory`] and the
//! estimate in [`Stats::table_bytes`] (`(01)^5000`: 20,000 infixes, 10^8 splits, 2.4 GB). The
//! universe is then built from a trie of all suffixes (node = infix; parent = the infix less its
//! last symbol, suffix link = less its first), ranked by (length, bytes) depth by depth; the
//! splits of `w` pair its ancestors with its suffix-link chain, so nothing is hashed or copied
//! per infix. That build, the context enumeration of budgeted searches and the enumeration
//! itself poll the deadline and the cancel flag (by work done: a batch tested against many
//! contexts counts the list entries and table walks of that test), and the contexts also stop
//! (at the last complete cost, like their cap, so exactly) when they would pass the memory
//! left. The memory limit counts everything a search holds, not only the stored languages
//! (see [`Limits::max_bytes`]).
//!
//! **Long demonstrations: a growing subset of the examples.** The universe of a few long
//! demonstrations is large (the infix closure of 10 strings of length 400 has about 800,000
//! infixes and 10^8 splits), but the cheapest consistent regex is often already the cheapest
//! one for a few of them. With one solution asked for, [`Incremental`] searches a subset `E`
//! of the examples `F` (at first the shortest positive alone), checks the answer against
//! every example with its DFA, adds the shortest positive and the shortest negative it gets
//! wrong outside `E`, and searches again, until the answer gets no example wrong. *Why the
//! last answer is minimal:* every regex consistent with `F` is consistent with `E ⊆ F`, so the
//! least cost on `E` is at most the least cost on `F`; the search on `E` is exact (the argument
//! above, with `E`'s infix closure as the universe), so its answer `R` has the least cost on
//! `E`; when `R` is consistent with `F` too, its cost is at most the least on `F`, hence equal.
//! Each round adds at least one example the last answer got wrong, so that answer never comes
//! back, and the rounds end, at the latest with `E = F`, which is the plain search. A round
//! that stops on a limit without an answer, or finds that no regex is consistent with `E`,
//! ends the whole search the same way (none is consistent with `F` within the limit either),
//! with [`Stats::max_level`] at least the level below the last answer's cost (every regex
//! consistent with `E` costs at least that answer's, least on a subset of `E`).
//! The answer may differ from the plain search's among regexes of the same least cost. This is
//! not exact for `K > 1` (two regexes equal on `E`'s infix closure may differ on `F`'s, and
//! top-K distinctness is defined on `F`'s closure and the caller's universe), so top-K always
//! searches every example at once; [`Stats::route`], [`Stats::rounds`] and
//! [`Stats::examples_searched`] say which universe was searched.
//!
//! *With noise tolerance* the objective of a regex `R` on a set of examples `X` is
//! `o_X(R) = cost(R) + λ · errors_X(R)`. For `E ⊆ F`, `errors_E(R) <= errors_F(R)`, so
//! `o_E(R) <= o_F(R)` for every `R` and the least objective on `E` is a *lower bound* `L` of
//! the least on `F` (and it only grows as `E` does); the objective on `F` of any answer, its
//! errors counted with the DFA, is an *upper bound* `U`. Each round searches `E` exactly (the
//! noise argument above, on `E`'s universe), raises `L` to what it proved and lowers `U` to the
//! best answer's `o_F`; once `U <= L` that answer has the least objective on `F`, and the search
//! ends with [`StopReason::Found`]. Otherwise the answer gets some example outside `E` wrong
//! (if it got none wrong there, `o_F = o_E = L`), and the shortest such positive and negative
//! join `E`; inside `E` it may get examples wrong at no loss, which is why only the ones outside
//! count, and why taking every example is no stop of its own: at `E = F`, `o_F = o_E = L`
//! ends it. A round ended by a limit proves only its bound: the search ends there with the
//! limit's stop reason, the best answer so far (its errors on `F`) and `L` in
//! [`Stats::lower_bound`].
//!
//! *Trimming first.* With noise tolerance and one solution (and [`Incremental`] not `Never`),
//! the noiseless subset route above runs first, with at most three quarters of the time limit,
//! changed so that it *sets aside* each string not worth fixing. With `R` the current regex
//! (the least consistent with the taken subset `E`), it looks at the strings `R` gets wrong
//! that are neither taken nor set aside. As the subset route does, it first tries the shortest
//! positive and the shortest negative of them together; for strings `W` demonstrated `m` times
//! in all it searches `E ∪ W` for the least consistent regex of cost below `cost(R) + λ · m`
//! (fixing them is worth at most their errors' price). If one exists, `W` joins `E` and that
//! regex is the next `R`; else it tries each string `w` alone, shortest first, and sets `w`
//! aside when no regex below `cost(R) + λ · m(w)` is consistent with `E ∪ {w}`. It ends when
//! every string `R` gets wrong is set aside, or on a limit (which ends only this stage). It is
//! a heuristic for the *answer*: each round's regex is scored on every demonstration, and the
//! least objective `T` among them is an upper bound of the least, which the later stages must
//! beat. It also proves a *floor* under every consistent regex, by the subset argument: a
//! regex consistent with every example is consistent with `E ∪ W`, so it costs at least the
//! least consistent regex of `E` (each `R`), and more than the last level `M` that a search of
//! `E ∪ W` completed without finding one. With nothing set aside, trimming *is* the subset
//! route of the consistent search below (the caps never bind), so that search is not run
//! again: when trimming ends with nothing wrong, its last regex is the least consistent one
//! (the subset route's proof); on a limit, its floor is what that search would have proved.
//! With strings set aside, the consistent search runs with what is left of three quarters of
//! the limit, below the cap `T` (a consistent regex dearer than `T` cannot be the answer, and a
//! search stopped by that cap proves a floor above `T`, which is all the enumeration below
//! needs), unless the floor is at `T` already. [`Stats::trimmed`] says what it found.
//! Exactness is unaffected: the answer is the least objective found by any stage, and the
//! proof below uses only bounds each stage proves.
//!
//! *The consistent search first.* With noise tolerance and one solution, the noiseless search
//! above (budgeted pruning included) runs first (after trimming, where it still has something
//! to find), on the same examples, within three quarters of the time limit; memory is held by
//! one search at a time. It takes the subset
//! route above under [`Incremental::Auto`] as under [`Incremental::Always`] (whatever the size
//! of the tables; [`Incremental::Never`] keeps it on every example): on figure 5's
//! demonstrations the least consistent regex is already the least on a few of them, and the
//! slowest of its 40 fits takes 6.5 s that way against 24.5 s on all 100 windows at once (the
//! 40 fits' demonstrations, one thread, one after the other on one machine). If it ends with
//! [`StopReason::Found`], its regex `R0` is consistent and of the least cost `c0` of any
//! consistent regex. Then (i) `o(R0) = c0` bounds the least objective from above; (ii) every
//! regex with no error costs at least `c0`, and every regex with an error has
//! `o(R) >= cost(R) + λ`. The noise-tolerant enumeration then takes only candidates that beat
//! the bar `b = min(best found, c0)`, and when it begins a level of cost `w`, every regex not
//! yet enumerated costs `w` or more, so its objective is at least `min(max(w, c0), w + λ)`;
//! once that reaches `b` nothing left can beat `b`, and the better of the two answers has the
//! least objective (ties keep `R0`). So the enumeration has to reach only `b - λ`, not `b`,
//! and stops at its first level when `c0 <= λ` plus the cheapest leaf. If a limit ends it at
//! a level of cost `L` first, the bound proven is the same minimum with `w` the next level's
//! cost; when it equals `b`, the answer is proven all the same and the outcome is `Found`. A
//! consistent search ended by a limit before any regex still proves a floor: no consistent
//! regex costs up to the last level `M` it completed (below its budget when pruned, the argument
//! of budgeted pruning; on a subset of the examples, none consistent with the subset), so the
//! floor is the next level's cost, and `b` is then the best the noise-tolerant search finds. One
//! that ends [`StopReason::Exhausted`] proves that no consistent regex exists (floor `∞`). [`Stats::consistent_first`] says what it found and whether its regex is the
//! answer. On figure 5's demonstrations (event strings over 4 symbols, λ = 200) the least
//! consistent regex costs 120-230, so every fit is proven by it with at most a shallow
//! enumeration, where the enumeration alone would have to reach the objective of the best
//! regex with errors and ended on the memory limit in 24 of 40 fits.
//!
//! *Polishing last.* With noise tolerance and one solution, a search that a time or memory
//! limit ends unproven (the bound proven below the answer's objective) polishes its answer: a
//! hill climb by edits of the regex tree, each candidate scored on every demonstration. An
//! edit, at any node, replaces the node by a small regex (a symbol, a union or sequence of two
//! symbols, the star of one of these or of every symbol's union, `ε`), puts one before or
//! after it or in a union with it, stars it or makes it optional, replaces it by a child, or
//! drops a child of a concatenation or union; each round takes the edit of least objective
//! (the first in a fixed order among equals) until none lowers it, 64 rounds, or the time
//! limit (without one, 250,000 candidates a climb, so that the result stays deterministic). It climbs from the answer, then from each other stage's regex (trimming's, the
//! consistent one, the enumeration's) while time is left, and keeps the least objective. The
//! enumeration leaves it a tenth of the time limit. It is a heuristic for the *answer* only:
//! the bound proven is unchanged, so when the climb reaches it the answer is proven
//! ([`StopReason::Found`]) by the same argument as above; a proven search never polishes, so
//! its answer is what it was. On 100 demonstrations of length up to 50 with 10% flipped labels
//! the exact stages reach cost levels near 120, while the intent costs 45-235 and pays for the
//! flips: an edit or two of a cheap answer (`(B|C|D|F)*` to `(B|C|D|F)*(FA)*`) often reaches
//! past the intent's objective (docs/BENCHMARKS.md). [`Stats::polished`] says what it did.
//! A proof of such an answer needs the consistent search's floor at the answer's objective: there,
//! each budget 15 units wider took 3-5 times as long (docs/BENCHMARKS.md, "What a proof would
//! take"), and the nearest of those answers, 30 units above its 10 s bound, took 108 s on the
//! subset route (29 minutes on every example at once).
//!
//! *Strings with both labels* (noise tolerance, [`Examples::with_multiplicity`]) are netted
//! before any search. A string `w` demonstrated `p` times positive and `n` times negative costs
//! every regex `λ · n` if it accepts `w` and `λ · p` if it rejects it, that is
//! `λ · min(p, n)` either way plus `λ · |p - n|` when it disagrees with the majority label. So
//! `w` is replaced by `|p - n|` demonstrations of the majority label (dropped when `p = n`),
//! and `o(R) = o'(R) + λ · m` for *every* regex `R`, `o'` the objective on the netted
//! demonstrations and `m = Σ min(p, n)` ([`Stats::unavoidable_errors`]). The same regexes are
//! least under `o` and `o'`, in the same order, and each solution's errors and the proven
//! bound are `o'`'s plus `m`. It matters for speed: the enumeration stops once its level reaches
//! the best objective, now `o'`, which is `λ · m` lower. With `K > 1` the dropped strings stay
//! in the universe, so that "distinct on `U`" means what it meant.
//!
//! **Threads.** The constructions of a level are cut into tasks (an operator, a range of scalar
//! operands, a range of 64-lane groups) that depend only on the sizes of the levels, never on
//! the thread count. Tasks read the stored languages and write a log of what they would store
//! or take, in order; the logs are merged in task order, each event applied exactly as the
//! single-threaded search applies it. So the outcome is the same for every thread count, and the
//! argument above holds unchanged: all constructions of a level have the same cost, so the first
//! stored construction of a vector is one of least cost whatever the order within the level.
//! A task leaves out of its log only what the merge would drop anyway: vectors stored before
//! the level began or already in its log, candidates whose objective is at or above the K-th
//! best known at the start of the level or found by the task itself (the merged K-th best can
//! only be lower), and, with one exact solution asked for, everything after its first solution.
//!
//! **The code.** `options`, `entry` and `search` are the public face (`entry` is [`synthesize`]:
//! the netting, then trimming (`trim`) and the consistent search first under noise, and
//! polishing (`polish`) last; `search` runs the engines of one
//! search: the plain one, then budgeted attempts, or the rounds of [`Incremental`]); `engine`
//! is the enumeration (`level`: prices in gcd units and the built levels; `task`: a level cut
//! into tasks; `kernel`: the bit-sliced constructions; `run`: the run loop and the merge);
//! `prune` is budgeted pruning (`context`, `preimage`, `enumerate`, `check`); `ledger` counts
//! the memory a search holds against [`Limits::max_bytes`]; `universe`, `store`, `bits` and
//! `stop` are shared by all of them.
//!
//! Layer: above `rerl-lang` (regex trees and cost models); `rerl-reward` and the `rerl` CLI call
//! [`synthesize`]; `cargo xtask bench synth DIR` measures it, and
//! `cargo run --release -p rerl-synth --example scale` its scaling with the demonstration length.
//!
//! **Architecture Invariant:** this crate does no I/O; among the workspace crates it depends only
//! on `rerl-lang` (and on rayon for its worker threads).

mod bits;
mod engine;
mod entry;
mod examples;
mod format;
mod ledger;
mod options;
mod polish;
mod prune;
mod search;
mod stop;
mod store;
mod trim;
mod universe;

pub use entry::synthesize;
pub use examples::{Count, Examples, Misclassified, SynthError};
pub use format::{parse_demonstrations, parse_examples, Demonstrations, Format, FormatError};
pub use options::{Incremental, Limits, OnProgress, Progress, SynthOptions};
pub use search::{ConsistentFirst, Outcome, Polished, Route, Solution, Stats, Trimmed};
pub use stop::StopReason;
