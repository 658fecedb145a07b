//! The regexes of the paper's tables (as restored in `shared/paper/NOTES.md` section 1): they
//! parse, print back unchanged, cost what the hand arithmetic says, and mean what their
//! descriptions say.

use rerl_lang::{strings_up_to, Alphabet, CostModel, LangError, Regex};

/// Table 3 (crafting, c1-c5), Table 5 (n1-n5): alphabet W I S G.
const CRAFTING: &[&str] = &[
    "ISW*S",
    "(W|I)G*(W|S)",
    "(W|I)(W|I)SG*",
    "WI(G|S)W*S",
    "(WI|IW)SGG*",
    "WISG",
    "(W|I|S|G)(W|I|S|G)",
    "WIS|WSI|IWS|ISW|SWI|SIW",
    "(W|I|S)(W|I|S)",
    "WISG|GSIW|WGSI|WSIG",
];

/// Table 3 (featured object collection, f1-f5): alphabet 0 1 B C.
const COLLECTION: &[&str] = &[
    "(0|1)(0|1)(B|C)",
    "(01(B|C))*",
    "((0|1)(0|1)B)*",
    "0(0|1|B|C)*0C",
    "(0|1)*C(10B)*",
];

/// Table 1 (bandit arms b1-b12): alphabet 0 1.
const BANDIT: &[&str] = &[
    "0?(1(10)?)*",
    "1?(01)*0?",
    "000*0(11)*",
    "(1?0)*1?1?(01?)*",
    "0?((01)?10?)*",
    "(1|01*01*0)*",
    "(1|01*0)*",
    "1*0?1*0?1*",
    "(0?1)*",
    "(1|011*01)*",
    "0*(01?|100*)",
    "(0?1)*00(10?)*",
];

fn parse_all(texts: &[&str], alphabet: &str) -> Result<Vec<Regex>, LangError> {
    let alphabet = Alphabet::new(alphabet)?;
    texts.iter().map(|t| Regex::parse(t, &alphabet)).collect()
}

#[test]
fn every_table_regex_parses_and_prints_back() -> Result<(), LangError> {
    for (texts, alphabet) in [(CRAFTING, "WISG"), (COLLECTION, "01BC"), (BANDIT, "01")] {
        for (text, regex) in texts.iter().zip(parse_all(texts, alphabet)?) {
            assert_eq!(&regex.to_string(), text);
        }
    }
    Ok(())
}

#[test]
fn table3_costs_under_table4() -> Result<(), LangError> {
    // Table 4: symbol 10, concat +5, union +20, star +20; an n-ary node of k children counts as
    // k - 1 binary nodes. Hand arithmetic:
    // c1 ISW*S:         I 10, S 10, W* 30, S 10, 3 concats 15                     = 75
    // c2 (W|I)G*(W|S):  W|I 40, G* 30, W|S 40, 2 concats 10                       = 120
    // c3 (W|I)(W|I)SG*: 40 + 40 + S 10 + G* 30, 3 concats 15                      = 135
    // c4 WI(G|S)W*S:    W 10, I 10, G|S 40, W* 30, S 10, 4 concats 20             = 120
    // c5 (WI|IW)SGG*:   WI 25, IW 25, union 20 -> 70; S 10, G 10, G* 30, 3 concats 15 = 135
    // f1 (0|1)(0|1)(B|C):  3 unions of 40, 2 concats 10                           = 130
    // f2 (01(B|C))*:       0 10, 1 10, B|C 40, 2 concats 10 -> 70, star 20        = 90
    // f3 ((0|1)(0|1)B)*:   40 + 40 + B 10, 2 concats 10 -> 100, star 20           = 120
    // f4 0(0|1|B|C)*0C:    0 10; 4 symbols 40 + 3 unions 60 -> 100, star -> 120;
    //                      0 10, C 10, 3 concats 15                               = 165
    // f5 (0|1)*C(10B)*:    (0|1)* 60, C 10, (10B)* 30 + 10 + 20 = 60, 2 concats 10 = 140
    let table4 = CostModel::table4();
    let crafting: Vec<u32> = parse_all(&CRAFTING[..5], "WISG")?
        .iter()
        .map(|r| table4.cost(r))
        .collect();
    assert_eq!(crafting, [75, 120, 135, 120, 135]);
    let collection: Vec<u32> = parse_all(COLLECTION, "01BC")?
        .iter()
        .map(|r| table4.cost(r))
        .collect();
    assert_eq!(collection, [130, 90, 120, 165, 140]);
    Ok(())
}

#[test]
fn bandit_costs_under_table2() -> Result<(), LangError> {
    // Table 2: symbol 20, concat +5, union +30, star +20, option +20.
    // b7 (1|01*0)*:  1 20; 01*0 = 20 + 40 + 20 + 2 concats 10 = 90; union 30 -> 140; star 20 = 160
    // b9 (0?1)*:     0? 40, 1 20, concat 5 -> 65, star 20                                  = 85
    // b8 1*0?1*0?1*: 3 x 1* 40 + 2 x 0? 40 = 200, 4 concats 20                              = 220
    let table2 = CostModel::table2();
    let costs: Vec<u32> = parse_all(&[BANDIT[6], BANDIT[8], BANDIT[7]], "01")?
        .iter()
        .map(|r| table2.cost(r))
        .collect();
    assert_eq!(costs, [160, 85, 220]);
    Ok(())
}

#[test]
fn bandit_arms_mean_their_descriptions() -> Result<(), LangError> {
    let alphabet = Alphabet::new("01")?;
    let zeros = |s: &str| s.chars().filter(|&c| c == '0').count();
    let ones = |s: &str| s.chars().filter(|&c| c == '1').count();
    type Intent = Box<dyn Fn(&str) -> bool>;
    let intents: Vec<(&str, Intent)> = vec![
        ("(1|01*01*0)*", Box::new(move |s| zeros(s) % 3 == 0)),
        ("(1|01*0)*", Box::new(move |s| zeros(s) % 2 == 0)),
        ("1*0?1*0?1*", Box::new(move |s| zeros(s) <= 2)),
        ("(0?1)*", Box::new(|s| !s.contains("00") && !s.ends_with('0'))),
        (
            "000*0(11)*",
            Box::new(move |s| {
                let n = s.find('1').unwrap_or(s.len());
                let (z, o) = s.split_at(n);
                !o.contains('0') && z.len() >= 3 && o.len() % 2 == 0
            }),
        ),
        ("0*(01?|100*)", Box::new(move |s| zeros(s) >= 1 && ones(s) <= 1)),
        ("1?(01)*0?", Box::new(|s| !s.contains("00") && !s.contains("11"))),
    ];
    for (text, intent) in intents {
        let dfa = Regex::parse(text, &alphabet)?.compile(&alphabet)?;
        for s in strings_up_to(&['0', '1'], 10) {
            assert_eq!(dfa.is_match(&s), intent(&s), "{text} on {s:?}");
        }
    }
    Ok(())
}

#[test]
fn crafting_tasks_accept_their_examples() -> Result<(), LangError> {
    let alphabet = Alphabet::new("WISG")?;
    let regexes = parse_all(CRAFTING, "WISG")?;
    let dfa = |i: usize| regexes[i].compile(&alphabet);
    assert!(dfa(0)?.is_match("ISWWS") && dfa(0)?.is_match("ISS") && !dfa(0)?.is_match("ISW"));
    assert!(dfa(1)?.is_match("WGGS") && dfa(1)?.is_match("IW") && !dfa(1)?.is_match("WGGI"));
    assert!(dfa(4)?.is_match("IWSG") && !dfa(4)?.is_match("IWS"));
    // n3: every permutation of W, I, S.
    let n3 = dfa(7)?;
    for s in strings_up_to(&['W', 'I', 'S', 'G'], 4) {
        let is_perm = s.len() == 3 && s.contains('W') && s.contains('I') && s.contains('S');
        assert_eq!(n3.is_match(&s), is_perm, "{s}");
    }
    Ok(())
}
