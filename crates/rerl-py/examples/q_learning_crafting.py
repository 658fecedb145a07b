"""Tabular Q-learning on an inferred regex reward, before and after refinement (numpy only).

For each crafting task of Table 3 (c1 ... c5):

1. sample 10 demonstrations (5 per label, appendix B.4) from a training environment and infer
   the reward with ``rerl.Rerl`` (Table 4 costs, K = 1);
2. refine it with the Q-learner's own behaviour: in the training environment and ``--refine-envs``
   more environments, in order, train the Q-learner on the current reward and take its greedy
   rollout; the first rollout not yet labelled is labelled by the **true** task, joins the
   demonstrations (``Rerl.demonstrations``) and the reward is refitted; until every rollout is
   labelled positive or ``--max-queries`` labels were asked;
3. in each of ``--envs`` unseen environments, train the same Q-learner on the inferred reward, on
   the refined one, and on the true reward (a model made of the task's own regex), and report the
   success rate of each greedy policy on the true task.

The Q-learner acts by objects (action ``i``: walk to object ``i`` along the shortest route and
interact, the last action ends the episode), is rewarded by the change in the model's degree of
match at each step (``RegexReward``'s dense mode) less ``--move-cost`` per MiniGrid action walked,
so that it takes short routes like the optimal agent. The environment is ``rerl.GridEpisode``, the
engine under ``rerl/Crafting-v0``: its routes and trajectories come from Rust, and each transition
is asked of it once and remembered (the environment is deterministic).

Run it with ``python crates/rerl-py/examples/q_learning_crafting.py``; ``--envs 3 --episodes 60``
is a quick check. Everything random is seeded by ``--seed``.
"""

from __future__ import annotations

import argparse
import time
from typing import Dict, List, Optional, Set, Tuple

import numpy as np

import rerl

# Seeds of the unseen test environments start here, those of the refinement environments at the
# second (the demonstrations' training environments are drawn from a ChaCha stream of --seed, so
# they do not collide with these in practice; a collision is checked and skipped below).
TEST_SEED_BASE = 1_000_000
REFINE_SEED_BASE = 2_000_000
# Object actions of a crafting environment: one per object slot (1 station, 2 each of W, I, G),
# and the last ends the episode; at most slots + station visits + 1 of them per episode.
SLOTS = 1 + 3 * 2
ACTIONS = SLOTS + 1
MAX_STEPS = SLOTS + rerl.gym.STATION_VISITS + 1
# Q values per (state, object actions taken).
QTable = Dict[Tuple[int, int], List[float]]
# The empty trajectory in the table's list of labels.
EMPTY = '""'


class World:
    """The object-action MDP of one environment, explored lazily: a state is the grid (which
    objects are left, where the agent stands) with the trajectory so far; each transition is
    asked of ``rerl.GridEpisode`` once (by replaying the actions that lead to its state)."""

    def __init__(self, env_seed: int) -> None:
        self.env_seed = env_seed
        self.trajectories: List[str] = []
        self.paths: List[Tuple[int, ...]] = []
        self.ids: Dict[Tuple[bytes, str], int] = {}
        # Per state and action: (next state, MiniGrid actions walked), or None when not asked yet.
        self.edges: List[List[Optional[Tuple[int, int]]]] = []
        self.start = self._state(rerl.GridEpisode("crafting", env_seed), ())

    def _state(self, episode: rerl.GridEpisode, path: Tuple[int, ...]) -> int:
        k = (episode.observation(), episode.trajectory)
        found = self.ids.get(k)
        if found is not None:
            return found
        self.ids[k] = len(self.trajectories)
        self.trajectories.append(episode.trajectory)
        self.paths.append(path)
        self.edges.append([None] * SLOTS)
        return len(self.trajectories) - 1

    def step(self, state: int, action: int) -> Tuple[int, int]:
        """The state after object action ``action`` (not the last) and the actions walked."""
        edge = self.edges[state][action]
        if edge is None:
            episode = rerl.GridEpisode("crafting", self.env_seed)
            for a in self.paths[state]:
                if a < episode.num_objects:
                    episode.step_object(a)
            moves = episode.step_object(action)[1] if action < episode.num_objects else 0
            edge = (self._state(episode, self.paths[state] + (action,)), moves)
            self.edges[state][action] = edge
        return edge


class Reward:
    """A model's dense reward: the degree of match of each trajectory, asked once."""

    def __init__(self, model: rerl.Rerl) -> None:
        self.model = model
        self.known: Dict[str, float] = {}

    def __call__(self, trajectory: str) -> float:
        value = self.known.get(trajectory)
        if value is None:
            value = float(self.model.degree_of_match([trajectory])[0])
            self.known[trajectory] = value
        return value


def greedy(values: List[float], rng: np.random.Generator) -> int:
    """The best action, ties broken at random."""
    top = max(values)
    best = [a for a, v in enumerate(values) if v == top]
    return best[0] if len(best) == 1 else int(rng.choice(best))


def q_learning(world: World, reward: Reward, episodes: int, rng: np.random.Generator,
               move_cost: float, alpha: float = 0.5) -> QTable:
    """Epsilon-greedy Q-learning (epsilon from 1 down to 0.05 over the first 70% of the
    episodes, no discount: the move cost makes long routes worse); returns the Q table over
    (state, steps taken). The values are Python floats in lists, which small tables update
    faster than numpy arrays."""
    q: QTable = {}

    def values(s: Tuple[int, int]) -> List[float]:
        v = q.get(s)
        if v is None:
            v = q[s] = [0.0] * ACTIONS
        return v

    for episode in range(episodes):
        epsilon = max(0.05, 1.0 - episode / (0.7 * episodes))
        state, steps = world.start, 0
        while True:
            v = values((state, steps))
            a = int(rng.integers(ACTIONS)) if rng.random() < epsilon else greedy(v, rng)
            if a == SLOTS:
                v[a] += alpha * (0.0 - v[a])
                break
            nxt, moves = world.step(state, a)
            r = reward(world.trajectories[nxt]) - reward(world.trajectories[state]) - move_cost * moves
            steps += 1
            done = steps >= MAX_STEPS
            target = r if done else r + max(values((nxt, steps)))
            v[a] += alpha * (target - v[a])
            state = nxt
            if done:
                break
    return q


def rollout(world: World, q: QTable, rng: np.random.Generator) -> str:
    """The greedy policy's trajectory."""
    state, steps = world.start, 0
    while steps < MAX_STEPS:
        v = q.get((state, steps))
        a = SLOTS if v is None else greedy(v, rng)
        if a == SLOTS:
            break
        state = world.step(state, a)[0]
        steps += 1
    return world.trajectories[state]


def learned(world: World, model: rerl.Rerl, args: argparse.Namespace, rng: np.random.Generator) -> str:
    """The trajectory of the Q-learner trained on ``model``'s reward in ``world``."""
    return rollout(world, q_learning(world, Reward(model), args.episodes, rng, args.move_cost), rng)


def refine(model: rerl.Rerl, truth: rerl.Regex, worlds: List[World], args: argparse.Namespace,
           rng: np.random.Generator) -> Tuple[rerl.Rerl, List[Tuple[str, bool]]]:
    """The refinement loop of ``Rerl.refine``, with the Q-learner's rollouts as the agent's
    trajectories; returns the refined model and the labels asked."""
    asked: List[Tuple[str, bool]] = []
    data = list(model.demonstrations or [])
    labelled: Dict[str, bool] = {}
    for t, label in data:
        labelled[t] = labelled.get(t, False) or label
    while len(asked) < args.max_queries:
        query = None
        for world in worlds:
            trajectory = learned(world, model, args, rng)
            if trajectory not in labelled:
                query = trajectory
                break
        if query is None:
            break  # every rollout is labelled (positive, or negative and not avoided)
        label = truth.matches(query)
        asked.append((query, label))
        labelled[query] = labelled.get(query, False) or label
        data.append((query, label))
        model = rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit([t for t, _ in data], [b for _, b in data])
    return model, asked


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("--tasks", default="c1,c2,c3,c4,c5")
    parser.add_argument("--envs", type=int, default=100, help="unseen test environments per task")
    parser.add_argument("--episodes", type=int, default=300, help="Q-learning episodes per environment")
    parser.add_argument("--demos", type=int, default=5, help="demonstrations per label (10 in all)")
    parser.add_argument("--refine-envs", type=int, default=4,
                        help="environments the demonstrator sees beside the training one")
    parser.add_argument("--max-queries", type=int, default=8, help="labels asked in the refinement")
    parser.add_argument("--move-cost", type=float, default=0.002, help="reward per MiniGrid action walked")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    tasks = {t["id"]: t for t in rerl.tasks()}
    rows = []
    start = time.monotonic()
    for i, task_id in enumerate(args.tasks.split(",")):
        task = tasks[task_id]
        truth = rerl.Regex(task["regex"], alphabet="WISG")
        demos = rerl.sample_demos(task_id, args.demos, args.seed + i)
        inferred = rerl.Rerl(cost="table4", k=1, alphabet="WISG").fit(demos["trajectories"], demos["labels"])
        true_model = rerl.Rerl.from_regexes([task["regex"]], cost="table4", alphabet="WISG")
        rng = np.random.default_rng([args.seed, i])
        refine_worlds = [World(demos["env_seed"])]
        refine_worlds += [World(REFINE_SEED_BASE + 1000 * i + j) for j in range(args.refine_envs)]
        refined, asked = refine(inferred, truth, refine_worlds, args, rng)
        models = {"inferred": inferred, "refined": refined, "true": true_model}
        successes = {name: 0 for name in models}
        tested = 0
        seen: Set[int] = {w.env_seed for w in refine_worlds}
        for j in range(args.envs):
            env_seed = TEST_SEED_BASE + 1000 * i + j
            if env_seed in seen:
                continue
            tested += 1
            world = World(env_seed)
            for name, model in models.items():
                # The same random numbers for each reward: equal rewards train equal agents.
                rng = np.random.default_rng([args.seed, i, j])
                successes[name] += truth.matches(learned(world, model, args, rng))
        rows.append((task_id, task["regex"], inferred.regexes[0], refined.regexes[0], asked,
                     {name: successes[name] / tested for name in models}))

    print(f"| task | intent | inferred from {2 * args.demos} demos | refined | labels asked "
          f"| success, inferred | success, refined | success, true reward | gap, refined (points) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for task_id, intent, regex, regex2, asked, ok in rows:
        gap = 100 * (ok["true"] - ok["refined"])
        cells = [r.replace("|", "\\|") for r in (intent, regex, regex2)]  # table cells
        labels = " ".join(f"{t or EMPTY}{'+' if label else '-'}" for t, label in asked) or "none"
        print(f"| {task_id} | `{cells[0]}` | `{cells[1]}` | `{cells[2]}` | {len(asked)}: {labels} "
              f"| {100 * ok['inferred']:.0f}% | {100 * ok['refined']:.0f}% | {100 * ok['true']:.0f}% | {gap:+.0f} |")
    within = sum(1 for *_, ok in rows if round(100 * (ok["true"] - ok["refined"]), 9) <= 5)
    within0 = sum(1 for *_, ok in rows if round(100 * (ok["true"] - ok["inferred"]), 9) <= 5)
    print(f"\nwithin 5 points of the true-reward agent on {within} of {len(rows)} tasks with refinement, "
          f"{within0} without; {args.envs} test environments, {args.episodes} episodes each, "
          f"{1 + args.refine_envs} refinement environments, at most {args.max_queries} labels, "
          f"move cost {args.move_cost}, seed {args.seed}; {time.monotonic() - start:.0f} s")


if __name__ == "__main__":
    main()
