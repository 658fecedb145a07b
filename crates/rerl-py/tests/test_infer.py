"""rerl.infer, rerl.infer_file and rerl.Regex: results, errors, limits, Ctrl-C, panics."""

import _thread
import pathlib
import threading
import time
import typing
from typing import Dict, List, Tuple

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rerl
from rerl import _rerl


def test_the_readme_snippet() -> None:
    res = rerl.infer(["WISG", "IWSGG"], ["WSG", "GIW"], cost="table4", top_k=3, timeout=60.0)
    assert res.found and res.stop_reason == "found"
    assert (res.regex, res.cost) == res.solutions[0]
    assert len(res.solutions) == 3
    costs = [c for _, c in res.solutions]
    assert costs == sorted(costs)
    assert set(res.stats) == {"infixes", "languages", "millis", "lower_bound", "polished"}
    assert res.stats["polished"] is None
    for regex, cost in res.solutions:
        r = rerl.Regex(regex)
        assert all(r.matches(s) for s in ["WISG", "IWSGG"])
        assert not any(r.matches(s) for s in ["WSG", "GIW"])
        assert r.cost("table4") == cost


def test_the_cli_example_file_gives_the_cli_answer(tmp_path: pathlib.Path) -> None:
    # crates/rerl-cli/tests/fixtures/lines.txt, whose answer the README shows: 00? at cost 65.
    path = tmp_path / "lines.txt"
    path.write_text("# One or more 0s.\n+ 0\n+ 00\n-\n- 1\n")
    res = rerl.infer_file(str(path))
    assert (res.regex, res.cost, res.found) == ("00?", 65, True)
    assert rerl.infer(["0", "00"], ["", "1"]).regex == "00?"


@pytest.mark.parametrize(
    "text,fmt",
    [
        ("+ WISG\n+ IWSG\n- WIG\n- SG\n", "lines"),
        ("some words\n++\nWISG\nIWSG\n--\nWIG\nSG\n", "sections"),
        (
            '{"trajectory": "WISG", "label": true}\n{"trajectory": "IWSG", "label": true}\n'
            '{"trajectory": "WIG", "label": false}\n{"trajectory": "SG", "label": false}\n',
            "jsonl",
        ),
    ],
)
def test_the_three_file_formats_agree_with_lists(tmp_path: pathlib.Path, text: str, fmt: str) -> None:
    path = tmp_path / f"demos.{fmt}"
    path.write_text(text)
    expected = rerl.infer(["WISG", "IWSG"], ["WIG", "SG"], cost="table2")
    for given_format in (None, fmt):
        res = rerl.infer_file(str(path), format=given_format, cost="table2")
        assert (res.regex, res.cost) == (expected.regex, expected.cost)


small = st.lists(st.text(alphabet="ab", max_size=4), max_size=4, unique=True)


@settings(max_examples=40, deadline=None)
@given(small, small)
def test_a_found_regex_is_consistent_and_costs_what_regex_says(positive: List[str], negative: List[str]) -> None:
    negative = [s for s in negative if s not in positive]
    res = rerl.infer(positive, negative, cost="table4", alphabet="ab", top_k=2)
    assert res.found or res.stop_reason == "exhausted"
    for regex, cost in res.solutions:
        r = rerl.Regex(regex, alphabet="ab")
        assert all(r.matches(s) for s in positive), (regex, positive)
        assert not any(r.matches(s) for s in negative), (regex, negative)
        assert r.cost("table4") == cost


def test_bad_input_names_the_example_by_index() -> None:
    with pytest.raises(ValueError, match=r"both a positive example \(positive\[1\]\) and a negative example \(negative\[0\]\)"):
        rerl.infer(["W", "IS"], ["IS"])
    with pytest.raises(ValueError, match=r"^negative\[1\]: symbol 'x' of \"Wx\" is not in the alphabet \"WISG\""):
        rerl.infer(["W"], ["I", "Wx"], alphabet="WISG")
    with pytest.raises(ValueError, match=r"^positive\[0\]: example \"W\*\""):
        rerl.infer(["W*"], ["I"])
    with pytest.raises(ValueError, match=r"^cost: bad cost model \"table9\""):
        rerl.infer(["W"], ["I"], cost="table9")
    with pytest.raises(ValueError, match="top_k"):
        rerl.infer(["W"], ["I"], top_k=0)
    with pytest.raises(ValueError, match="alphabet"):
        rerl.infer(["W"], ["I"], alphabet="WW")
    with pytest.raises(TypeError):
        rerl.infer("WISG", ["I"])  # a str is a Sequence[str] to a type checker, not to pyo3


def test_file_errors_name_the_file_and_line(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "bad.txt"
    path.write_text("+ WS\n- I\n+ I\n")
    with pytest.raises(ValueError, match=r"bad\.txt: the string \"I\" is both a positive example \(line 3\)"):
        rerl.infer_file(str(path))
    with pytest.raises(OSError, match="cannot read"):
        rerl.infer_file(str(tmp_path / "missing.txt"))
    with pytest.raises(ValueError, match="unknown format"):
        rerl.infer_file(str(path), format="csv")


def test_a_limit_is_an_outcome_not_an_error() -> None:
    res = rerl.infer(["WISG", "IWSGG"], ["WSG", "GIW"], cost="table4", max_cost=30)
    assert not res.found
    assert res.stop_reason == "max_cost"
    assert res.regex is None and res.solutions == []


def test_noise_tolerates_a_mislabelled_example() -> None:
    positive, negative = ["aa", "aaaa", "aaaaaa", "aab"], ["a", "aaa", "b", "aaaaa"]
    assert rerl.infer(positive, negative).regex == "(aab?)*"  # cost 110, consistent
    # (aa)* costs 65 and misses one example: 65 + 40 < 110.
    res = rerl.infer(positive, negative, noise=40)
    assert (res.regex, res.cost, res.found) == ("(aa)*", 65, True)


def test_noise_counts_demonstrations_with_their_multiplicity(tmp_path: pathlib.Path) -> None:
    # WIS is shown twice as rewarding and once as not: without noise that is a contradiction
    # naming both; with noise every demonstration counts, as `rerl infer --noise` counts them.
    positive, negative = ["WIS", "WIS", "IWS", "WWS"], ["WIS", "SG", "GS"]
    with pytest.raises(ValueError, match="both a positive example"):
        rerl.infer(positive, negative, cost="table4")
    res = rerl.infer(positive, negative, cost="table4", noise=50)
    # (I|W)*S pays for the one negative WIS; rejecting WIS would pay for its two positives.
    assert (res.regex, res.cost, res.found) == ("(I|W)*S", 75, True)
    assert res.errors == 1 and res.stats["lower_bound"] == 75 + 50
    assert res.objective == 75 + 50
    exact = rerl.infer(["WIS"], ["SG"], cost="table4")
    assert exact.stats["lower_bound"] is None and exact.objective is None
    path = tmp_path / "noisy.txt"
    path.write_text("".join(f"+ {p}\n" for p in positive) + "".join(f"- {n}\n" for n in negative))
    assert rerl.infer_file(str(path), cost="table4", noise=50).regex == "(I|W)*S"
    labels = [True] * len(positive) + [False] * len(negative)
    model = rerl.Rerl(noise=50).fit(positive + negative, labels)
    assert list(model.score(["IWS", "GS"])) == [1.0, 0.0]


def test_noise_takes_whole_floats_and_refuses_the_rest() -> None:
    positive, negative = ["aa", "aaaa", "aaaaaa", "aab"], ["a", "aaa", "b", "aaaaa"]
    as_int = rerl.infer(positive, negative, noise=40)
    as_float = rerl.infer(positive, negative, noise=40.0)
    assert (as_float.regex, as_float.cost) == (as_int.regex, as_int.cost) == ("(aa)*", 65)
    assert rerl.infer(["WISG"], ["SG"], noise=200.0).found
    model = rerl.Rerl(noise=200.0).fit(["WISG", "IWSG", "WIG"], [True, True, False])
    assert rerl.Rerl.from_json(model.to_json()).to_json() == model.to_json()
    assert '"noise": 200' in model.to_json()
    for bad, message in [
        (40.5, r"noise: 40\.5 is not a whole number"),
        (float("nan"), "noise: NaN is not a whole number"),
        (float("inf"), "noise: inf is not a whole number"),
        (-1, "noise: -1 is negative"),
        (-1.0, "noise: -1 is negative"),
        (2.0**40, "larger than the largest cost 4294967295"),
        (2**200, "larger than the largest cost"),
    ]:
        with pytest.raises(ValueError, match=message):
            rerl.infer(positive, negative, noise=bad)
        with pytest.raises(ValueError, match=message):
            rerl.Rerl(noise=bad)
    with pytest.raises(TypeError, match="noise: expected a number of cost units, not str"):
        rerl.infer(positive, negative, noise="40")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="not a bool"):
        rerl.infer(positive, negative, noise=True)


def test_stop_reason_names_are_the_stubs_literal() -> None:
    assert typing.get_args(rerl.StopReason) == _rerl.STOP_REASONS
    assert len(set(_rerl.STOP_REASONS)) == 6
    res = rerl.infer(["WISG", "IWSGG"], ["WSG", "GIW"], cost="table4", max_cost=30)
    assert res.stop_reason in _rerl.STOP_REASONS


def test_regex_parse_errors_name_the_position() -> None:
    with pytest.raises(ValueError, match="position 0"):
        rerl.Regex(")W")
    with pytest.raises(ValueError, match="position"):
        rerl.Regex("W|")
    with pytest.raises(ValueError, match="not in the alphabet"):
        rerl.Regex("WX", alphabet="WISG")
    r = rerl.Regex("(W|I)G*")
    assert str(r) == "(W|I)G*" and r.matches("WGG") and not r.matches("GW")
    assert r.cost("table4") == 75
    assert not r.matches("WZ")
    dot = r.to_dot()
    assert dot.startswith("digraph") and "doublecircle" in dot
    assert '0 -> 1 [label="W,I"]' in dot and '1 -> 1 [label="G"]' in dot


def hard_problem() -> Tuple[List[str], List[str]]:
    """A search that takes far longer than a second here (random strings, uniform costs)."""
    import random

    rng = random.Random(7)
    seen: set[str] = set()
    positive: List[str] = []
    negative: List[str] = []
    while len(positive) + len(negative) < 40:
        s = "".join(rng.choice("abcd") for _ in range(rng.randint(3, 9)))
        if s not in seen:
            seen.add(s)
            (positive if len(positive) < 20 else negative).append(s)
    return positive, negative


def test_ctrl_c_stops_a_long_search_within_a_second() -> None:
    positive, negative = hard_problem()
    fired: Dict[str, float] = {}

    def interrupt() -> None:
        fired["at"] = time.monotonic()
        _thread.interrupt_main()

    timer = threading.Timer(1.0, interrupt)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        rerl.infer(positive, negative, cost="uniform", timeout=120.0)
    ended = time.monotonic()
    timer.join()
    assert "at" in fired, "the search ended before the interrupt"
    assert ended - fired["at"] < 1.0, f"stopped {ended - fired['at']:.2f} s after Ctrl-C"
    assert ended - start < 5.0


def test_the_gil_is_released_during_a_search() -> None:
    positive, negative = hard_problem()
    ticks: List[float] = []
    stop = threading.Event()

    def tick() -> None:
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    thread = threading.Thread(target=tick)
    thread.start()
    res = rerl.infer(positive, negative, cost="uniform", timeout=1.0)
    stop.set()
    thread.join()
    assert res.stop_reason == "timeout" and not res.found
    assert len(ticks) > 20, "a Python thread could not run while the search ran"


def test_no_panic_crosses_into_python() -> None:
    with pytest.raises(RuntimeError, match="internal error in rerl.*deliberate panic"):
        _rerl._testing.panic()
    with pytest.raises(RuntimeError, match="internal error in rerl.*deliberate panic on the search thread"):
        _rerl._testing.panic_in_worker()


def test_an_unproven_noisy_answer_is_polished() -> None:
    # The CLI's fixture noisy-partial.txt (a benchmark problem: 50 demonstrations, 5 labels
    # flipped): 2 s is far too short to prove its answer, so the best regex found is polished.
    path = pathlib.Path(__file__).parents[2] / "rerl-cli" / "tests" / "fixtures" / "noisy-partial.txt"
    res = rerl.infer_file(str(path), cost="table4", alphabet="ABCDEF", noise=200, timeout=2.0)
    assert not res.found and res.stop_reason in ("timeout", "memory")
    p = res.stats["polished"]
    assert p is not None
    assert set(p) == {"from", "objective", "starts", "moves", "candidates", "local_optimum", "millis", "answer"}
    assert res.cost is not None and res.errors is not None
    objective = res.cost + 200 * res.errors
    assert res.objective == objective
    assert p["objective"] <= p["from"]
    assert p["answer"] == (p["objective"] < p["from"])
    if p["answer"]:
        assert p["objective"] == objective
    bound = res.stats["lower_bound"]
    assert bound is not None and bound < objective
