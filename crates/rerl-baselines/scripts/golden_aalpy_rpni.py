#!/usr/bin/env python3
"""Write crates/rerl-baselines/tests/golden/aalpy_rpni.txt, the golden file of tests/rpni_aalpy.rs.

Run by hand, never by CI:

    python3 -m venv /tmp/aalpy-venv && /tmp/aalpy-venv/bin/pip install aalpy
    /tmp/aalpy-venv/bin/python crates/rerl-baselines/scripts/golden_aalpy_rpni.py \
        > crates/rerl-baselines/tests/golden/aalpy_rpni.txt

For each of 20 seeded samples it runs AALpy's RPNI, `run_RPNI(data, automaton_type='dfa')` (the
default `algorithm='gsm'`, no input completion), and records the number of states of the learned
DFA, whether it accepts each of 50 seeded probe strings, and the sequence of merges and
promotions (the `log` of the `GsmRPNI` object that `run_RPNI` builds; the script builds a second
one to read it and checks that it learns the same DFA). A probe whose run meets a missing
transition (a symbol the state never saw in the data) is rejected, which is how rerl's `Rpni`
scores. Everything random comes from `random.Random(seed)`, so the file is reproducible.

Format (one sample = three lines, strings written as plain symbols, the empty string as nothing):

    sample <seed> alphabet <symbols> states <n>
    data <+|-><string> ...          the labelled strings, in the order given to run_RPNI
    steps m:<red>:<blue> | p:<blue> ...   merges of a blue state into a red one, promotions
    probes <string>:<0|1> ...       50 probe strings and AALpy's verdict
"""
import random
import sys
from importlib.metadata import version

from aalpy.learning_algs import run_RPNI
from aalpy.learning_algs.deterministic_passive.GsmRPNI import GsmRPNI

N_SAMPLES = 20
N_PROBES = 50


# Target languages the labels come from; a few have structure RPNI can find, some are random.
def target(kind, rng, alphabet):
    if kind == 0:
        return lambda s: s.count(alphabet[0]) % 2 == 0
    if kind == 1:
        pat = alphabet[0] + alphabet[1]
        return lambda s: pat in s
    if kind == 2:
        return lambda s: s.endswith(alphabet[-1])
    if kind == 3:
        return lambda s: len(s) % 3 == 1
    table = {}

    def random_label(s):
        if s not in table:
            table[s] = rng.random() < 0.5
        return table[s]

    return random_label


def random_string(rng, alphabet, max_len):
    n = rng.randint(0, max_len)
    return "".join(rng.choice(alphabet) for _ in range(n))


def sample(seed):
    rng = random.Random(seed)
    alphabet = "ab" if seed % 3 else "abc"
    label = target(seed % 5, rng, alphabet)
    n = rng.randint(6, 30)
    strings = []
    for _ in range(n):
        s = random_string(rng, alphabet, 7)
        if s not in strings:
            strings.append(s)
    data = [(s, label(s)) for s in strings]
    # Probes: mostly over the alphabet, some longer than the data, a few with a foreign symbol.
    probes = []
    for i in range(N_PROBES):
        s = random_string(rng, alphabet, 10)
        if i % 10 == 9:
            pos = rng.randint(0, len(s))
            s = s[:pos] + "z" + s[pos:]
        probes.append(s)
    return alphabet, data, probes


def accepts(model, s):
    state = model.initial_state
    for symbol in s:
        if symbol not in state.transitions:
            return False
        state = state.transitions[symbol]
    return state.is_accepting


def main():
    print(f"# AALpy {version('aalpy')}, "
          f"python {sys.version.split()[0]}: run_RPNI(data, automaton_type='dfa')")
    for seed in range(N_SAMPLES):
        alphabet, data, probes = sample(seed)
        order = [("+" if y else "-") + s for s, y in data]
        # run_RPNI sorts its argument in place; it gets its own copy of the given order.
        model = run_RPNI([(tuple(s), y) for s, y in data], automaton_type="dfa", print_info=False)
        gsm = GsmRPNI([(tuple(s), y) for s, y in data], "dfa", print_info=False)
        again = gsm.run_rpni()
        assert len(again.states) == len(model.states)
        assert all(accepts(again, p) == accepts(model, p) for p in probes)
        steps = []
        for kind, states in gsm.log:
            names = ["".join(state) for state in states]
            steps.append(("m:" if kind == "merge" else "p:") + ":".join(names))
        print(f"sample {seed} alphabet {alphabet} states {len(model.states)}")
        print("data " + " ".join(order))
        print("steps " + " ".join(steps))
        print("probes " + " ".join(f"{p}:{int(accepts(model, p))}" for p in probes))


if __name__ == "__main__":
    main()
