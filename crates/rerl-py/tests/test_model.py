"""rerl.Rerl: fit, score, save and load."""

import _thread
import json
import pathlib
import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rerl
from test_infer import hard_problem

TRAJECTORIES = ["WISG", "IWSG", "IWSGG", "WIG", "SG", "WSG"]
LABELS = [True, True, True, False, False, False]


@pytest.fixture(scope="module")
def model() -> rerl.Rerl:
    return rerl.Rerl(cost="table4", k=3).fit(TRAJECTORIES, LABELS)


def test_fit_returns_the_model_and_scores_are_numpy(model: rerl.Rerl) -> None:
    scores = model.score(["WISG", "GG"])
    assert isinstance(scores, np.ndarray) and scores.dtype == np.float64
    assert scores[0] == pytest.approx(1.0) and scores[1] < 0.5
    rejected = model.score(["Z"])
    assert rejected[0] == 0.0 and not np.signbit(rejected[0])
    assert len(model.regexes) == 3
    assert model.alphabet == "GISW"
    weights = [e["weight"] for e in model.explain()]
    assert abs(sum(weights) - 1.0) < 1e-12


@settings(max_examples=60, deadline=None)
@given(st.text(alphabet="WISGx", max_size=7))
def test_score_agrees_with_regex_matches(model: rerl.Rerl, s: str) -> None:
    explained = model.explain()
    expected = sum(e["weight"] for e in explained if rerl.Regex(e["regex"], alphabet=model.alphabet).matches(s))
    assert model.score([s])[0] == pytest.approx(expected, abs=1e-12)


def test_save_and_load_round_trip(model: rerl.Rerl, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "reward.json"
    model.save(str(path))
    back = rerl.Rerl.load(str(path))
    assert back.regexes == model.regexes
    assert back.explain() == model.explain()
    probe = ["WISG", "IWSGGG", "", "SGG", "WIWSG", "Q"]
    assert np.array_equal(back.score(probe), model.score(probe))
    assert np.array_equal(back.degree_of_match(probe), model.degree_of_match(probe))


def test_load_names_the_bad_field(model: rerl.Rerl, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "reward.json"
    model.save(str(path))
    saved = json.loads(path.read_text())
    saved["regexes"][0]["regex"] = "W|"
    path.write_text(json.dumps(saved))
    with pytest.raises(ValueError, match=r"reward\.json: regexes\[0\]"):
        rerl.Rerl.load(str(path))
    saved = json.loads(path.read_text())
    saved["regexes"][0]["regex"] = model.regexes[0]
    saved["regexes"][0]["cost"] += 1
    path.write_text(json.dumps(saved))
    with pytest.raises(ValueError, match=r"regexes\[0\]: .* costs"):
        rerl.Rerl.load(str(path))
    path.write_text("{}")
    with pytest.raises(ValueError, match="not a saved Rerl model"):
        rerl.Rerl.load(str(path))


def test_fit_errors() -> None:
    with pytest.raises(ValueError, match=r"both a positive example \(trajectories\[0\]\) and a negative example \(trajectories\[2\]\)"):
        rerl.Rerl().fit(["WS", "I", "WS"], [True, False, False])
    with pytest.raises(ValueError, match="2 trajectories but 1 labels"):
        rerl.Rerl().fit(["WS", "I"], [True])
    with pytest.raises(RuntimeError, match="not fitted"):
        rerl.Rerl().score(["W"])
    with pytest.raises(rerl.SearchLimit, match="no consistent regex found: the search stopped by max_cost") as limit:
        rerl.Rerl(max_cost=10).fit(TRAJECTORIES, LABELS)
    assert limit.value.stop_reason == "max_cost" and isinstance(limit.value, RuntimeError)
    with pytest.raises(ValueError, match="cost"):
        rerl.Rerl(cost="nope")


def test_from_regexes_is_the_true_reward() -> None:
    true = rerl.Rerl.from_regexes(["(WI|IW)SGG*"], cost="table4", alphabet="WISG")
    assert list(true.score(["WISG", "IWSGG", "WIS", "SG"])) == [1.0, 1.0, 0.0, 0.0]
    assert true.regexes == ["(WI|IW)SGG*"]


def test_a_model_pickles_through_its_json(model: rerl.Rerl) -> None:
    import copy
    import pickle

    for back in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model)):
        assert back.explain() == model.explain()
    assert rerl.Rerl.from_json(model.to_json()).regexes == model.regexes


def test_a_timeout_is_a_search_limit_naming_it() -> None:
    # Random strings under uniform costs: far more than 0.3 s of search (test_infer's problem).
    positive, negative = hard_problem()
    model = rerl.Rerl(cost="uniform", timeout=0.3)
    with pytest.raises(rerl.SearchLimit, match="stopped by timeout") as limit:
        model.fit(positive + negative, [True] * len(positive) + [False] * len(negative))
    assert limit.value.stop_reason == "timeout"
    with pytest.raises(RuntimeError, match="not fitted"):
        model.regexes


def test_ctrl_c_cancels_a_fit() -> None:
    # The cancel flag must reach rerl-reward's fit: without it the search runs its 120 s.
    positive, negative = hard_problem()
    timer = threading.Timer(1.0, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        rerl.Rerl(cost="uniform", timeout=120.0).fit(positive + negative, [True] * 20 + [False] * 20)
    timer.join()
    assert time.monotonic() - start < 10.0


def test_fit_reports_why_its_search_ended(model: rerl.Rerl) -> None:
    assert model.stop_reason == "found"
    assert rerl.Rerl.from_regexes(["WG*"]).stop_reason is None
    assert rerl.Rerl.from_json(model.to_json()).stop_reason is None


def test_universe_and_threads_reach_the_reward_model(tmp_path: pathlib.Path) -> None:
    # Without an alphabet, rerl-reward's fit takes it from the examples and the universe.
    wide = rerl.Rerl(cost="table4", k=3, universe=["WISGZ"], threads=1).fit(TRAJECTORIES, LABELS)
    assert wide.alphabet == "GISWZ"
    assert rerl.Rerl(cost="table4", k=3, threads=1).fit(TRAJECTORIES, LABELS).alphabet == "GISW"
    saved = json.loads(wide.to_json())
    assert (saved["universe"], saved["threads"]) == (["WISGZ"], 1)
    path = tmp_path / "wide.json"
    wide.save(path)
    assert rerl.Rerl.load(path).to_json() == wide.to_json()
    plain = json.loads(rerl.Rerl(k=1).fit(TRAJECTORIES, LABELS).to_json())
    assert "universe" not in plain and "threads" not in plain  # as saved before these settings
    with pytest.raises(ValueError, match="threads: must be at least 1"):
        rerl.Rerl(threads=0)
