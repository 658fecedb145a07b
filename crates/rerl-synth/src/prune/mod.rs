//! Budgeted pruning: with a cost budget `B`, a language first built at level `h` is stored only
//! if some *context* (a regex with one hole) of cost at most `B - h` turns it into a consistent
//! regex. Every subterm of a consistent regex of cost `<= B` passes that test (the rest of the
//! regex is such a context), so every consistent regex of cost `<= B` is still found, with its
//! least cost (see the crate doc). Contexts are enumerated once, exactly, up to a cost `k`; only
//! levels `h >= B - k` are pruned.
//!
//! A context without a star above the hole is *affine*: on the examples it maps a language `L`
//! to `K ∪ ⋃_{w ∈ L} W[w]` (concatenation with a fixed language, union with one and `?` all
//! distribute over union). It is kept as that effect `(K, W)`, deduplicated (two contexts with
//! the same effect accept the same holes, and extend to the same effects), and tested on 64
//! candidates at once: a candidate fits iff it holds no string whose `W` row has a negative and,
//! for every positive outside `K`, some string whose row has it. A context with a star is an
//! affine *outer* part over `(I)*`, `I` a chain of steps evaluated exactly on the universe.
//!
//! The enumeration leaves out only contexts equal to cheaper enumerated ones: `A(B□) = (AB)□`,
//! `(□B)C = □(BC)` and `A|(B|□) = (A|B)|□` (the merged sibling is stored no dearer: those low
//! levels are complete), `(A□)B` is enumerated as `A(□B)`, and `□**`, `□?*`, `□*?`, `□??`
//! reduce. A dead context (a negative accepted whatever the hole, or a positive no hole can
//! reach) is dropped with its extensions, which stay dead. While a level is built, the fixed
//! operand of a product or union rules out the contexts whose lists it cannot meet
//! ([`Pruner::alive`](check::Pruner::alive)); that is a necessary condition only, the exact test follows.

//!
//! In four parts, each depending only on those listed before it: [`context`] (a context's test
//! lists and the steps of its inner chain), [`preimage`] (a chain's preimages and the cheap tests
//! of star contexts), [`enumerate`] (the contexts of one budget, by cost) and [`check`] (the
//! [`Pruner`], testing new vectors against them).

mod check;
mod context;
mod enumerate;
mod preimage;

pub(crate) use check::{Fixed, PruneScratch, Pruner};
pub(crate) use enumerate::{Sources, CONTEXT_CAP};
