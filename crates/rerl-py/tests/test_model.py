"""rerl.Rerl: fit, score, save and load."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rerl

TRAJECTORIES = ["WISG", "IWSG", "IWSGG", "WIG", "SG", "WSG"]
LABELS = [True, True, True, False, False, False]


@pytest.fixture(scope="module")
def model():
    return rerl.Rerl(cost="table4", k=3).fit(TRAJECTORIES, LABELS)


def test_fit_returns_the_model_and_scores_are_numpy(model):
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
def test_score_agrees_with_regex_matches(model, s):
    explained = model.explain()
    expected = sum(e["weight"] for e in explained if rerl.Regex(e["regex"], alphabet=model.alphabet).matches(s))
    assert model.score([s])[0] == pytest.approx(expected, abs=1e-12)


def test_save_and_load_round_trip(model, tmp_path):
    path = tmp_path / "reward.json"
    model.save(str(path))
    back = rerl.Rerl.load(str(path))
    assert back.regexes == model.regexes
    assert back.explain() == model.explain()
    probe = ["WISG", "IWSGGG", "", "SGG", "WIWSG", "Q"]
    assert np.array_equal(back.score(probe), model.score(probe))
    assert np.array_equal(back.degree_of_match(probe), model.degree_of_match(probe))


def test_load_names_the_bad_field(model, tmp_path):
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


def test_fit_errors():
    with pytest.raises(ValueError, match=r"both a positive example \(trajectories\[0\]\) and a negative example \(trajectories\[2\]\)"):
        rerl.Rerl().fit(["WS", "I", "WS"], [True, False, False])
    with pytest.raises(ValueError, match="2 trajectories but 1 labels"):
        rerl.Rerl().fit(["WS", "I"], [True])
    with pytest.raises(RuntimeError, match="not fitted"):
        rerl.Rerl().score(["W"])
    with pytest.raises(RuntimeError, match="no consistent regex found: the search stopped by max_cost"):
        rerl.Rerl(max_cost=10).fit(TRAJECTORIES, LABELS)
    with pytest.raises(ValueError, match="cost"):
        rerl.Rerl(cost="nope")


def test_from_regexes_is_the_true_reward():
    true = rerl.Rerl.from_regexes(["(WI|IW)SGG*"], cost="table4", alphabet="WISG")
    assert list(true.score(["WISG", "IWSGG", "WIS", "SG"])) == [1.0, 1.0, 0.0, 0.0]
    assert true.regexes == ["(WI|IW)SGG*"]


def test_a_model_pickles_through_its_json(model):
    import copy
    import pickle

    for back in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model)):
        assert back.explain() == model.explain()
    assert rerl.Rerl.from_json(model.to_json()).regexes == model.regexes
