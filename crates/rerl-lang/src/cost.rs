//! Additive cost models (NOTES.md section 2).

use crate::{LangError, Regex};

/// A regex cost. Costs are small integers (the paper's are multiples of 5).
pub type Cost = u32;

/// The price of each node kind; a regex costs the sum over its nodes.
///
/// An n-ary concatenation or union of `k` children is priced as `k - 1` binary nodes, so a tree's
/// cost does not depend on how it is associated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct CostModel {
    /// A task symbol `a`.
    pub symbol: Cost,
    /// `ε`.
    pub epsilon: Cost,
    /// `∅` (never useful in a solution; priced like a symbol unless given).
    pub empty: Cost,
    /// Each binary concatenation.
    pub concat: Cost,
    /// Each binary union.
    pub union: Cost,
    /// `e*`, on top of `e`.
    pub star: Cost,
    /// `e?`, on top of `e`.
    pub option: Cost,
}

const KEYS: &[&str] = &["symbol", "epsilon", "empty", "concat", "union", "star", "option"];

impl CostModel {
    /// Table 2 of the paper (the contextual bandit): symbol 20, concat 5, union 30, star 20,
    /// option 20, ε 20.
    pub const fn table2() -> Self {
        CostModel {
            symbol: 20,
            epsilon: 20,
            empty: 20,
            concat: 5,
            union: 30,
            star: 20,
            option: 20,
        }
    }

    /// Table 4 of the paper (the gridworlds): symbol 10, concat 5, union 20, star 20, option 100,
    /// ε 10.
    pub const fn table4() -> Self {
        CostModel {
            symbol: 10,
            epsilon: 10,
            empty: 10,
            concat: 5,
            union: 20,
            star: 20,
            option: 100,
        }
    }

    /// Every node costs 1.
    pub const fn uniform() -> Self {
        CostModel {
            symbol: 1,
            epsilon: 1,
            empty: 1,
            concat: 1,
            union: 1,
            star: 1,
            option: 1,
        }
    }

    /// A preset by name (`table2`, `table4`, `uniform`) or the textual form
    /// `symbol=20,concat=5,union=30,star=20,option=20,epsilon=20`.
    ///
    /// In the textual form every key but `empty` is required; `empty` defaults to `symbol`.
    ///
    /// ```
    /// use rerl_lang::CostModel;
    /// assert_eq!(CostModel::parse("table2")?, CostModel::table2());
    /// let m = CostModel::parse("symbol=20,concat=5,union=30,star=20,option=20,epsilon=20")?;
    /// assert_eq!(m, CostModel::table2());
    /// # Ok::<(), rerl_lang::LangError>(())
    /// ```
    pub fn parse(text: &str) -> Result<Self, LangError> {
        let bad = |reason: String| LangError::BadCostModel {
            input: text.to_string(),
            reason,
        };
        match text.trim() {
            "table2" => return Ok(Self::table2()),
            "table4" => return Ok(Self::table4()),
            "uniform" => return Ok(Self::uniform()),
            _ => {}
        }
        let mut values: [Option<Cost>; 7] = [None; 7];
        for part in text.split(',') {
            let part = part.trim();
            if part.is_empty() {
                continue;
            }
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| bad(format!("{part:?} is not of the form key=value")))?;
            let key = key.trim();
            let index = KEYS.iter().position(|k| *k == key).ok_or_else(|| {
                bad(format!(
                    "unknown cost key {key:?} (known: {}; presets: table2, table4, uniform)",
                    KEYS.join(", ")
                ))
            })?;
            let value: Cost = value.trim().parse().map_err(|_| {
                bad(format!(
                    "value {:?} of {key:?} is not a non-negative integer",
                    value.trim()
                ))
            })?;
            if values[index].replace(value).is_some() {
                return Err(bad(format!("key {key:?} given twice")));
            }
        }
        for (i, key) in KEYS.iter().enumerate() {
            if values[i].is_none() && *key != "empty" {
                return Err(bad(format!("missing key {key:?}")));
            }
        }
        let symbol = values[0].expect("checked");
        Ok(CostModel {
            symbol,
            epsilon: values[1].expect("checked"),
            empty: values[2].unwrap_or(symbol),
            concat: values[3].expect("checked"),
            union: values[4].expect("checked"),
            star: values[5].expect("checked"),
            option: values[6].expect("checked"),
        })
    }

    /// The cost of `regex` under this model, saturating at `Cost::MAX` (huge prices would
    /// otherwise overflow).
    ///
    /// ```
    /// use rerl_lang::{CostModel, Regex};
    /// // (W|I)G* under Table 4: 10 + 10 + 20 (union) + 10 + 20 (star) + 5 (concat)
    /// let r = Regex::concat(vec![
    ///     Regex::union(vec![Regex::sym('W'), Regex::sym('I')]),
    ///     Regex::star(Regex::sym('G')),
    /// ]);
    /// assert_eq!(CostModel::table4().cost(&r), 75);
    /// ```
    pub fn cost(&self, regex: &Regex) -> Cost {
        match regex {
            Regex::Empty => self.empty,
            Regex::Epsilon => self.epsilon,
            Regex::Symbol(_) => self.symbol,
            Regex::Concat(v) => self.nary(v, self.concat),
            Regex::Union(v) => self.nary(v, self.union),
            Regex::Star(e) => self.cost(e).saturating_add(self.star),
            Regex::Option(e) => self.cost(e).saturating_add(self.option),
        }
    }
}

impl CostModel {
    /// The children's costs plus `price` per binary node, saturating.
    fn nary(&self, children: &[Regex], price: Cost) -> Cost {
        let nodes = Cost::try_from(children.len().saturating_sub(1)).unwrap_or(Cost::MAX);
        let own = price.saturating_mul(nodes);
        children
            .iter()
            .fold(own, |sum, e| sum.saturating_add(self.cost(e)))
    }
}

impl std::fmt::Display for CostModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "symbol={},concat={},union={},star={},option={},epsilon={}",
            self.symbol, self.concat, self.union, self.star, self.option, self.epsilon
        )?;
        if self.empty != self.symbol {
            write!(f, ",empty={}", self.empty)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textual_form_round_trips() {
        for m in [CostModel::table2(), CostModel::table4(), CostModel::uniform()] {
            assert_eq!(CostModel::parse(&m.to_string()).unwrap(), m);
        }
    }

    #[test]
    fn unknown_key_is_named() {
        let e = CostModel::parse("symbol=1,concat=1,union=1,star=1,option=1,epsilon=1,kleene=3").unwrap_err();
        assert!(e.to_string().contains("kleene"), "{e}");
    }
}
