"""Rerl.refine and rerl.act: the optimal agent's trajectories as the queries, the loop of
rerl-reward, the model kept or left unchanged."""

import _thread
import json
import pathlib
import time
from typing import Callable, List, Optional, Type

import pytest

import rerl

# c5 of Table 3: make a pickaxe (wood and iron in either order, the station), then mine gems.
TASK = "(WI|IW)SGG*"
DEMOS = ["IWSG", "WISGG", "G"]
LABELS = [True, True, False]
SEEDS = [3, 4, 5, 6]


def fitted() -> rerl.Rerl:
    return rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit(DEMOS, LABELS)


def test_the_model_keeps_its_demonstrations_in_memory_and_in_json(tmp_path: pathlib.Path) -> None:
    model = fitted()
    assert model.demonstrations == list(zip(DEMOS, LABELS))
    model.save(tmp_path / "m.json")
    loaded = rerl.Rerl.load(tmp_path / "m.json")
    assert loaded.demonstrations == model.demonstrations and loaded.regexes == model.regexes
    assert rerl.Rerl.from_regexes([TASK]).demonstrations is None


def test_a_model_saved_before_it_kept_demonstrations_loads_and_refuses_to_refine() -> None:
    saved = json.loads(fitted().to_json())
    del saved["demonstrations"]
    old = rerl.Rerl.from_json(json.dumps(saved))
    assert old.demonstrations is None and old.regexes == fitted().regexes
    with pytest.raises(ValueError, match="no demonstrations"):
        old.refine(lambda t: True, env_seeds=[3])


def test_a_labeler_that_always_says_yes_stops_after_one_round() -> None:
    model = fitted()
    before = rerl.act(model, world="crafting", seed=3)
    assert before is not None
    asked: List[str] = []

    def yes(trajectory: str) -> bool:
        asked.append(trajectory)
        return True

    result = model.refine(yes, world="crafting", env_seeds=[3])
    assert asked == [before]
    assert result.queries == [(before, True)]
    assert len(result.rounds) == 1 and result.stop_reason == "all_positive"
    assert result.rounds[0]["kind"] == "label" and result.rounds[0]["agent"] == [before]
    assert model.demonstrations == list(zip(DEMOS, LABELS)) + [(before, True)]
    assert result.agent == [before] == [rerl.act(model, seed=3)]


def test_the_queries_are_the_optimal_agents_trajectories_and_the_task_is_met() -> None:
    truth = rerl.Regex(TASK, alphabet="WISG")
    model = fitted()
    result = model.refine(truth.matches, env_seeds=SEEDS, max_queries=8)
    assert result.stop_reason == "all_positive", result
    assert result.env_seeds == SEEDS
    # Replaying the answers one at a time gives each round's agent: the queries are exactly its
    # trajectories, in the environments' order.
    data = list(zip(DEMOS, LABELS))
    for round, (trajectory, label) in zip(result.rounds, result.queries):
        replay = rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit([t for t, _ in data], [b for _, b in data])
        agent = [rerl.act(replay, seed=s) for s in SEEDS]
        assert round["agent"] == agent and round["regexes"] == replay.regexes
        known = {t for t, _ in data}
        first = next(t for t in agent if t not in known)
        assert (round["trajectory"], round["label"]) == (first, label) == (trajectory, truth.matches(trajectory))
        assert round["env_seed"] == SEEDS[agent.index(first)]
        data.append((trajectory, label))
    assert model.demonstrations == data
    assert result.agent == [rerl.act(model, seed=s) for s in SEEDS]
    assert all(t is not None and truth.matches(t) for t in result.agent)


def test_the_budget_ends_the_loop() -> None:
    result = fitted().refine(rerl.Regex(TASK, alphabet="WISG").matches, env_seeds=SEEDS, max_queries=1)
    assert len(result.queries) == 1 and result.stop_reason == "budget"
    assert fitted().refine(lambda t: True, env_seeds=SEEDS, max_queries=0).stop_reason == "budget"


class LabelerFailed(Exception):
    pass


def refine_raising(then: Callable[[List[str]], None], error: Type[BaseException]) -> List[str]:
    """Refines `fitted()` with a labeler that notes each trajectory, calls `then` on the notes and
    answers no; asserts that refine raises `error` and leaves the model as it was. Returns the
    trajectories asked."""
    model = fitted()
    before = model.to_json()
    calls: List[str] = []

    def labeler(trajectory: str) -> bool:
        calls.append(trajectory)
        then(calls)
        return False

    with pytest.raises(error):
        model.refine(labeler, env_seeds=SEEDS)
    assert model.to_json() == before and model.demonstrations == list(zip(DEMOS, LABELS))
    return calls


def test_a_raising_labeler_raises_out_of_refine_with_the_model_unchanged() -> None:
    def fail_on_the_second(calls: List[str]) -> None:
        if len(calls) == 2:
            raise LabelerFailed(calls[-1])

    assert len(refine_raising(fail_on_the_second, LabelerFailed)) == 2


def test_a_labeler_that_returns_no_bool_is_a_type_error() -> None:
    model = fitted()
    before = model.to_json()
    with pytest.raises(TypeError, match="not a bool"):
        model.refine(lambda t: "yes", env_seeds=[3])  # type: ignore[arg-type, return-value]
    assert model.to_json() == before


def over_specific() -> rerl.Rerl:
    # Three station visits: the station serves at most STATION_VISITS (2) in an episode, so the
    # regex accepts nothing feasible in any crafting environment.
    model = rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit(["SSS", "S", "SS"], [True, False, False])
    assert rerl.gym.STATION_VISITS == 2 and rerl.act(model, seed=3) is None
    return model


def test_where_the_model_accepts_nothing_feasible_demonstrate_is_asked() -> None:
    truth = rerl.Regex(TASK, alphabet="WISG")
    true_model = rerl.Rerl.from_regexes([TASK], alphabet="WISG")
    asked: List[int] = []

    def demonstrate(seed: int) -> Optional[str]:
        asked.append(seed)
        return rerl.act(true_model, seed=seed)

    model = over_specific()
    result = model.refine(truth.matches, env_seeds=[3], max_queries=8, demonstrate=demonstrate)
    given = rerl.act(true_model, seed=3)
    assert given is not None and asked[0] == 3
    assert result.rounds[0]["kind"] == "demonstration" and result.rounds[0]["agent"] == [None]
    assert result.queries[0] == (given, True)
    assert (given, True) in (model.demonstrations or [])
    assert rerl.act(model, seed=3) is not None


def test_without_demonstrate_such_environments_are_skipped() -> None:
    model = over_specific()
    calls: List[str] = []

    def labeler(trajectory: str) -> bool:
        calls.append(trajectory)
        return True

    result = model.refine(labeler, env_seeds=[3])
    assert calls == [] and result.queries == [] and result.stop_reason == "nothing_to_ask"
    # Skipped: nothing asked there, so no round and no query counted against max_queries.
    assert result.rounds == []
    assert result.agent == [None]


def test_an_infeasible_demonstration_is_a_value_error_naming_it() -> None:
    model = over_specific()
    before = model.to_json()
    with pytest.raises(ValueError, match="SSS"):
        model.refine(lambda t: True, env_seeds=[3], demonstrate=lambda seed: "SSS")
    assert model.to_json() == before


def test_refine_and_act_in_the_collection_world() -> None:
    # f2 of Table 3 in spirit: pairs of a 0-object then a 1-object, each followed by B or C.
    task = rerl.Regex("(01(B|C))*", alphabet="01BC")
    model = rerl.Rerl(cost="table4", k=1, alphabet="01BC").fit(["01B", "01B01C"], [True, True])
    seeds = [1, 2, 3]
    result = model.refine(task.matches, world="collection", env_seeds=seeds, max_queries=8,
                          demonstrate=lambda seed: rerl.act(rerl.Rerl.from_regexes(["(01(B|C))*"], alphabet="01BC"),
                                                            world="collection", seed=seed))
    assert result.stop_reason in ("all_positive", "nothing_to_ask", "budget")
    assert result.agent == [rerl.act(model, world="collection", seed=s) for s in seeds]
    for t in result.agent:
        assert t is None or task.matches(t) or result.stop_reason != "all_positive"


def test_bad_arguments_are_value_errors() -> None:
    model = fitted()
    with pytest.raises(ValueError, match="world"):
        model.refine(lambda t: True, world="mars", env_seeds=[3])
    with pytest.raises(ValueError, match="env_seeds"):
        model.refine(lambda t: True, env_seeds=[])
    with pytest.raises(ValueError, match="alphabet"):
        model.refine(lambda t: True, world="collection", env_seeds=[3])
    with pytest.raises(ValueError, match="world"):
        rerl.act(model, world="mars", seed=3)
    with pytest.raises(RuntimeError, match="not fitted"):
        rerl.act(rerl.Rerl(), seed=3)


def test_the_labeler_may_read_the_model_which_changes_only_at_the_end() -> None:
    model = fitted()
    seen: List[List[str]] = []

    def labeler(trajectory: str) -> bool:
        seen.append(model.regexes)
        return rerl.Regex(TASK, alphabet="WISG").matches(trajectory)

    result = model.refine(labeler, env_seeds=SEEDS)
    assert seen and all(r == fitted().regexes for r in seen)
    assert model.regexes == result.regexes


def test_ctrl_c_during_refine_raises_and_leaves_the_model_unchanged() -> None:
    def interrupt(calls: List[str]) -> None:
        _thread.interrupt_main()
        # The calling thread polls for signals every 50 ms and then asks nothing more.
        time.sleep(0.3)

    assert len(refine_raising(interrupt, KeyboardInterrupt)) == 1


def test_show_chooses_where_the_agent_would_do_nothing() -> None:
    # f2's failure with drawn environments: fitted where the only large blue object was a cube,
    # the regex is `01C`; shown 2 of 12 candidates, the agent picks environments without a large
    # blue cube (where it would do nothing), a demonstration is asked there, the regex widens.
    task = rerl.Regex("(01(B|C))*", alphabet="01BC")
    truth = rerl.Rerl.from_regexes(["(01(B|C))*"], alphabet="01BC")

    def demonstrate(seed: int) -> Optional[str]:
        return rerl.act(truth, world="collection", seed=seed)

    def model() -> rerl.Rerl:
        return rerl.Rerl(cost="table4", k=1, alphabet="01BC").fit(["01C", "00C", "11C"], [True, False, False])

    assert model().regexes == ["01C"]
    # The training environment first: one where the agent acts (it has a large blue cube).
    first = next(s for s in range(40) if rerl.act(model(), world="collection", seed=s) is not None)
    # Candidates with a trajectory that does the task (as the agent figure draws them).
    seeds = [first] + [s for s in range(24) if s != first and demonstrate(s) is not None][:11]
    nothing = [s for s in seeds[1:] if rerl.act(model(), world="collection", seed=s) is None]
    assert nothing, "the candidates must hold an environment without a large blue cube"
    chosen = model()
    result = chosen.refine(task.matches, world="collection", env_seeds=seeds, show=2, demonstrate=demonstrate)
    assert len(result.env_seeds) == 3 and result.env_seeds[0] == seeds[0]
    assert result.env_seeds[1] == nothing[0]
    assert all(r["env_seed"] in result.env_seeds for r in result.rounds)
    assert result.rounds[0]["kind"] == "demonstration" and result.rounds[0]["env_seed"] == nothing[0]
    assert chosen.regexes != ["01C"]
    # The same loop as refine on the environments it chose, in that order.
    plain = model().refine(task.matches, world="collection", env_seeds=result.env_seeds, demonstrate=demonstrate)
    assert plain.queries == result.queries and plain.env_seeds == result.env_seeds
    assert plain.agent == result.agent and plain.stop_reason == result.stop_reason
