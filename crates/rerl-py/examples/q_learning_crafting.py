"""Tabular Q-learning on an inferred regex reward (numpy only).

For each crafting task of Table 3 (c1 ... c5):

1. sample 10 demonstrations (5 per label, appendix B.4) from a training environment and infer
   the reward with ``rerl.Rerl`` (Table 4 costs, K = 1);
2. in each of ``--envs`` unseen environments, train tabular Q-learning with ``actions="objects"``
   on that reward (``rerl.gym.RegexReward``, terminal mode: the DFA state is part of the
   observation, so the reward is Markovian), and the same agent on the true reward (a model made
   of the task's own regex);
3. report the success rate of each greedy policy on the **true** task.

Run it with ``python crates/rerl-py/examples/q_learning_crafting.py`` (about a few minutes);
``--envs 3 --episodes 60`` is a quick check. Everything random is seeded by ``--seed``.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from typing import Any, DefaultDict, Dict, List, Tuple

import gymnasium
import numpy as np
import numpy.typing as npt

import rerl
from rerl.gym import CraftingEnv, RegexReward

# Seeds of the unseen test environments start here (the demonstrations' training environments
# are drawn from a ChaCha stream of --seed, so they do not collide with these in practice; a
# collision is checked and skipped below).
TEST_SEED_BASE = 1_000_000


State = Tuple[bytes, Tuple[int, ...]]
QTable = DefaultDict[State, npt.NDArray[np.float64]]


def key(obs: Dict[str, Any]) -> State:
    """The tabular state: the grid (which objects are left, where the agent is) and the DFA states."""
    return obs["obs"].tobytes(), tuple(int(s) for s in obs["dfa"])


def q_learning(env: RegexReward, env_seed: int, episodes: int, rng: np.random.Generator,
               alpha: float = 0.5, gamma: float = 1.0) -> QTable:
    """Epsilon-greedy Q-learning in the environment of ``env_seed`` (epsilon from 1 down to
    0.05 over the first 70% of the episodes); returns the Q table."""
    n = actions(env)
    q: QTable = defaultdict(lambda: np.zeros(n))
    for episode in range(episodes):
        epsilon = max(0.05, 1.0 - episode / (0.7 * episodes))
        obs, _ = env.reset(seed=env_seed)
        s = key(obs)
        done = False
        while not done:
            a = int(rng.integers(n)) if rng.random() < epsilon else greedy(q[s], rng)
            obs, r, terminated, truncated, _ = env.step(a)
            s2 = key(obs)
            done = terminated or truncated
            target = float(r) if done else float(r) + gamma * float(q[s2].max())
            q[s][a] += alpha * (target - q[s][a])
            s = s2
    return q


def actions(env: RegexReward) -> int:
    """How many actions ``env`` has (object actions: a ``Discrete`` space)."""
    space = env.action_space
    assert isinstance(space, gymnasium.spaces.Discrete)
    return int(space.n)


def greedy(values: npt.NDArray[np.float64], rng: np.random.Generator) -> int:
    best = np.flatnonzero(values == values.max())
    return int(rng.choice(best))


def rollout(env: RegexReward, env_seed: int, q: QTable, rng: np.random.Generator) -> str:
    """The greedy policy's trajectory."""
    obs, info = env.reset(seed=env_seed)
    done = False
    while not done:
        s = key(obs)
        a = greedy(q[s], rng) if s in q else actions(env) - 1
        obs, _, terminated, truncated, info = env.step(a)
        done = terminated or truncated
    trajectory: str = info["trajectory"]
    return trajectory


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--tasks", default="c1,c2,c3,c4,c5")
    parser.add_argument("--envs", type=int, default=100, help="unseen test environments per task")
    parser.add_argument("--episodes", type=int, default=300, help="Q-learning episodes per environment")
    parser.add_argument("--demos", type=int, default=5, help="demonstrations per label (10 in all)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--mode", default="dense", choices=["dense", "terminal"],
                        help="RegexReward's reward: the change in degree of match, or the score at the end")
    args = parser.parse_args()

    tasks = {t["id"]: t for t in rerl.tasks()}
    rows: List[Tuple[str, str, str, float, float]] = []
    start = time.monotonic()
    for i, task_id in enumerate(args.tasks.split(",")):
        task = tasks[task_id]
        truth = rerl.Regex(task["regex"], alphabet="WISG")
        demos = rerl.sample_demos(task_id, args.demos, args.seed + i)
        inferred = rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit(demos["trajectories"], demos["labels"])
        true_model = rerl.Rerl.from_regexes([task["regex"]], cost="table4", alphabet="WISG")
        rng = np.random.default_rng([args.seed, i])
        successes = {"inferred": 0, "true": 0}
        tested = 0
        for j in range(args.envs):
            env_seed = TEST_SEED_BASE + 1000 * i + j
            if env_seed == demos["env_seed"]:
                continue
            tested += 1
            for name, model in (("inferred", inferred), ("true", true_model)):
                env = RegexReward(CraftingEnv(actions="objects"), model, mode=args.mode)
                q = q_learning(env, env_seed, args.episodes, rng)
                successes[name] += truth.matches(rollout(env, env_seed, q, rng))
        rows.append((task_id, task["regex"], inferred.regexes[0],
                     successes["inferred"] / tested, successes["true"] / tested))

    print(f"| task | intent | inferred from {2 * args.demos} demos | success, inferred reward "
          f"| success, true reward | gap (points) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for task_id, intent, regex, ok_inferred, ok_true in rows:
        gap = 100 * (ok_true - ok_inferred)
        intent, regex = (r.replace("|", "\\|") for r in (intent, regex))  # a table cell
        print(f"| {task_id} | `{intent}` | `{regex}` | {100 * ok_inferred:.0f}% | {100 * ok_true:.0f}% | {gap:+.0f} |")
    within = sum(1 for *_, a, b in rows if 100 * (b - a) <= 5)
    print(f"\nwithin 5 points of the true-reward agent on {within} of {len(rows)} tasks; "
          f"{args.envs} test environments, {args.episodes} episodes each, seed {args.seed}; "
          f"{time.monotonic() - start:.0f} s")


if __name__ == "__main__":
    main()
