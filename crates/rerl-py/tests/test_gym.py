"""The gymnasium environments and the RegexReward wrapper."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

import rerl
from rerl.gym import RegexReward


@pytest.mark.parametrize("env_id", ["rerl/Crafting-v0", "rerl/Collection-v0"])
@pytest.mark.parametrize("actions", ["minigrid", "objects"])
def test_check_env(env_id: str, actions: str) -> None:
    env = gymnasium.make(env_id, actions=actions)
    check_env(env.unwrapped, skip_render_check=True)


def test_reset_is_the_rerl_envs_environment_of_the_seed() -> None:
    env = gymnasium.make("rerl/Crafting-v0")
    obs, info = env.reset(seed=3)
    assert info == {"events": "", "trajectory": "", "env_seed": 3}
    again, _ = env.reset(seed=3)
    assert np.array_equal(obs, again)
    other, _ = env.reset(seed=4)
    assert not np.array_equal(obs, other)
    walls = obs[:, :, 0]
    assert (walls[0] == 2).all() and (walls[:, -1] == 2).all()
    assert (walls == 10).sum() == 1  # one agent


def run_objects(env: gymnasium.Env[Any, Any], order: Sequence[int]) -> List[Dict[str, Any]]:
    """Takes object actions in `order`, then `done`; returns the infos."""
    infos = []
    for a in order:
        _, _, terminated, truncated, info = env.step(a)
        infos.append(info)
        assert not terminated
    _, _, terminated, _, info = env.step(action_count(env) - 1)
    assert terminated
    infos.append(info)
    return infos


def action_count(env: gymnasium.Env[Any, Any]) -> int:
    space = env.action_space
    assert isinstance(space, spaces.Discrete)
    return int(space.n)


def test_object_actions_collect_and_the_trajectory_is_feasible() -> None:
    env = gymnasium.make("rerl/Crafting-v0", actions="objects", counts=(1, 1, 1))
    obs, info = env.reset(seed=5)
    grid_env = env.unwrapped
    assert isinstance(grid_env, rerl.gym.GridEnv)
    ep = grid_env.episode
    codes = [code for code, *_ in ep.objects()]
    assert codes == ["S", "W", "I", "G"]
    infos = run_objects(env, [1, 2, 0, 3, 3])
    assert [i["events"] for i in infos] == ["W", "I", "S", "G", "", ""]
    assert infos[-1]["trajectory"] == "WISG"
    assert ep.is_feasible("WISG")
    assert infos[0]["moves"] > 0 and infos[4]["moves"] == 0  # the gem is gone


def test_the_station_serves_its_visit_cap() -> None:
    env = gymnasium.make("rerl/Crafting-v0", actions="objects", counts="W=1,I=1,G=1", max_steps=20)
    env.reset(seed=1)
    infos = run_objects(env, [0, 0, 0])
    assert [i["events"] for i in infos] == ["S", "S", "", ""]


def test_minigrid_actions_follow_minigrid() -> None:
    env = gymnasium.make("rerl/Collection-v0", objects=["01C"] * 5)
    env.reset(seed=2)
    _, reward, terminated, truncated, info = env.step(4)  # drop: nothing happens
    assert (reward, terminated, truncated, info["events"]) == (0.0, False, False, "")
    _, _, terminated, _, _ = env.step(6)  # done
    assert terminated


def test_truncation() -> None:
    env = gymnasium.make("rerl/Crafting-v0", max_steps=3)
    env.reset(seed=0)
    flags = [env.step(0)[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_bad_options_are_value_errors() -> None:
    with pytest.raises(ValueError, match="actions"):
        rerl.gym.CraftingEnv(actions="keys")
    with pytest.raises(ValueError, match="counts"):
        rerl.gym.CraftingEnv(counts="W=1,I=x,G=1")
    with pytest.raises(ValueError, match="objects"):
        rerl.gym.CollectionEnv(objects=["01C", "21C"])


class Scripted(gymnasium.Env[int, int]):
    """An environment whose steps emit given events, for exact reward checks."""

    observation_space = spaces.Discrete(1)  # type: ignore[assignment]
    action_space = spaces.Discrete(1)  # type: ignore[assignment]

    def __init__(self, events: Sequence[str]) -> None:
        self.script = list(events)
        self.t = 0

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[int, Dict[str, Any]]:
        super().reset(seed=seed)
        self.t = 0
        return 0, {"events": ""}

    def step(self, action: int) -> Tuple[int, float, bool, bool, Dict[str, Any]]:
        ev = self.script[self.t]
        self.t += 1
        return 0, 7.0, self.t == len(self.script), False, {"events": ev}


# Two regexes of different costs, so of different weights.
def model() -> rerl.Rerl:
    return rerl.Rerl.from_regexes(["ab*", "a(b|c)"], cost="table2", alphabet="abc")


def rewards(env: RegexReward) -> Tuple[List[float], List[Tuple[int, ...]], Dict[str, Any]]:
    env.reset(seed=0)
    out: List[float] = []
    states: List[Tuple[int, ...]] = []
    done = False
    info: Dict[str, Any] = {}
    while not done:
        _, r, terminated, truncated, info = env.step(0)
        out.append(float(r))
        states.append(info["dfa_states"])
        done = terminated or truncated
    return out, states, info


def test_terminal_rewards_on_hand_made_episodes() -> None:
    m = model()
    w = m.explain()
    assert [e["cost"] for e in w] == [rerl.Regex("ab*").cost("table2"), rerl.Regex("a(b|c)").cost("table2")]
    out, states, info = rewards(RegexReward(Scripted(["a", "", "b"]), m))
    assert out == [0.0, 0.0, pytest.approx(w[0]["weight"] + w[1]["weight"])]
    assert info["rerl_trajectory"] == "ab" and info["env_reward"] == 7.0
    out, _, _ = rewards(RegexReward(Scripted(["a", "c"]), m))
    assert out == [0.0, pytest.approx(w[1]["weight"])]
    out, states, _ = rewards(RegexReward(Scripted(["a", "x", "b"]), m))
    assert out == [0.0, 0.0, 0.0]
    dfas = m.dfas()
    assert states[1] == tuple(d.num_states for d in dfas)  # a foreign symbol: the absorbing state


def test_dense_rewards_telescope_to_the_degree_of_match() -> None:
    m = model()
    script = ["a", "", "b", "b"]
    out, _, _ = rewards(RegexReward(Scripted(script), m, mode="dense"))
    prefixes = ["", "a", "a", "ab", "abb"]
    dom = m.degree_of_match(prefixes)
    assert out == pytest.approx(list(np.diff(dom)))
    assert sum(out) == pytest.approx(m.score(["abb"])[0] - dom[0])


def test_the_wrapper_adds_dfa_states_to_the_observation() -> None:
    m = rerl.Rerl.from_regexes(["(WI|IW)SGG*"], cost="table4", alphabet="WISG")
    env = RegexReward(rerl.gym.CraftingEnv(actions="objects", counts=(1, 1, 1)), m)
    with pytest.warns(UserWarning, match="different from the unwrapped"):
        check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=5)
    assert set(obs) == {"obs", "dfa"} and obs["dfa"].tolist() == [0]
    total = 0.0
    for a in [1, 2, 0, 3, 4]:
        obs, r, terminated, truncated, info = env.step(a)
        total += float(r)
    assert terminated and total == 1.0
    dfa = m.dfas()[0]
    assert dfa.is_accepting(int(obs["dfa"][0])) and info["trajectory"] == "WISG"
    with pytest.raises(ValueError, match="mode"):
        RegexReward(env, m, mode="sparse")


def test_render_modes() -> None:
    env = gymnasium.make("rerl/Crafting-v0", render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert isinstance(text, str) and "S" in text
    env = gymnasium.make("rerl/Crafting-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_tasks_and_demos() -> None:
    tasks = {t["id"]: t for t in rerl.tasks()}
    assert tasks["c5"]["regex"] == "(WI|IW)SGG*" and tasks["c5"]["world"] == "crafting"
    d = rerl.sample_demos("c5", 3, 42)
    assert len(d["trajectories"]) == 6 == len(d["labels"])
    truth = rerl.Regex(tasks["c5"]["regex"], alphabet="WISG")
    assert all(truth.matches(t) == l for t, l in zip(d["trajectories"], d["labels"]))
    with pytest.raises(ValueError, match="c9"):
        rerl.sample_demos("c9", 3, 42)
