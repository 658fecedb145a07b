"""The paper's gridworlds as gymnasium environments, and the ``RegexReward`` wrapper.

``import rerl`` registers ``rerl/Crafting-v0`` and ``rerl/Collection-v0``::

    env = gymnasium.make("rerl/Crafting-v0")                     # MiniGrid's 7 actions
    env = gymnasium.make("rerl/Crafting-v0", actions="objects")  # action i: go to object i
    obs, info = env.reset(seed=3)   # the environment of seed 3, as rerl-envs samples it

Observations are the fully observed grid, ``uint8`` of shape ``(17, 17, 3)`` indexed
``[y, x, channel]``: channel 0 what is in the cell (1 free, 2 wall, 10 agent, 11 wood, 12 iron,
13 station, 14 gem, 15 featured object), channel 1 a featured object's features
(size * 4 + colour * 2 + shape), channel 2 the agent's direction (0 right, 1 down, 2 left, 3 up).
``info["events"]`` is what this step added to the trajectory (``""`` or one object's code: ``W``,
``I``, ``S``, ``G``, or a 3-character code such as ``01C``) and ``info["trajectory"]`` the
trajectory so far. The environments' own reward is 0: the reward comes from a model, through
``RegexReward``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Sequence, SupportsFloat, Tuple, Union

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from . import _rerl

if TYPE_CHECKING:
    from ._rerl import Rerl

SIZE = _rerl.SIZE
"""Side of the grid, outer walls included (rerl-envs' ``SIZE``)."""

MINIGRID_ACTIONS = _rerl.ACTIONS
"""MiniGrid's seven actions, in MiniGrid's order (rerl-envs' ``Action::ALL``)."""

STATION_VISITS = _rerl.STATION_VISITS
"""Station visits that count in one crafting episode (rerl-envs' ``DEFAULT_STATION_VISITS``)."""

Observation = npt.NDArray[np.uint8]
"""A grid observation: ``uint8`` of shape ``(SIZE, SIZE, 3)``."""

Action = Union[int, np.integer[Any]]
"""An action: an int, or a numpy integer as ``action_space.sample()`` gives."""

Info = Dict[str, Any]


class GridEnv(gymnasium.Env[Observation, np.int64]):
    """A crafting or featured-collection environment of ``rerl-envs``.

    ``actions="minigrid"`` gives MiniGrid's 7 actions; ``actions="objects"`` gives one action per
    object slot (walk to object ``i`` along the shortest route and interact; a no-op when the
    object is gone or absent) and a last action that ends the episode, so that tabular methods
    can learn. ``max_steps`` truncates an episode (default: 4 * 17 * 17 MiniGrid actions, or
    object slots + station visits + 1 object actions).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        world: str,
        slots: int,
        actions: str = "minigrid",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        contents: Optional[Dict[str, Any]] = None,
    ) -> None:
        if actions not in ("minigrid", "objects"):
            raise ValueError(f"actions: {actions!r} is neither 'minigrid' nor 'objects'")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of {self.metadata['render_modes']}")
        self._world = world
        self._contents: Dict[str, Any] = contents or {}
        self.actions = actions
        self.slots = slots
        self.render_mode = render_mode
        default_steps: int
        if actions == "minigrid":
            self.action_space = spaces.Discrete(len(MINIGRID_ACTIONS))
            default_steps = 4 * SIZE * SIZE
        else:
            self.action_space = spaces.Discrete(slots + 1)
            default_steps = slots + STATION_VISITS + 1
        self.max_steps = default_steps if max_steps is None else int(max_steps)
        if self.max_steps < 1:
            raise ValueError(f"max_steps: {max_steps} is not a positive number of steps")
        self.observation_space = spaces.Box(0, 255, shape=(SIZE, SIZE, 3), dtype=np.uint8)
        # Fail at construction on bad contents, not at the first reset.
        self.episode = _rerl.GridEpisode(world, 0, **self._contents)
        self._steps = 0

    def _observation(self) -> Observation:
        obs: Observation = np.frombuffer(self.episode.observation(), dtype=np.uint8).reshape(SIZE, SIZE, 3).copy()
        return obs

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[Observation, Info]:
        """Starts an episode in the environment of ``seed`` (the one ``rerl-envs`` samples from
        that seed); without a seed, in one drawn from the environment's generator."""
        super().reset(seed=seed)
        env_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63))
        self.episode = _rerl.GridEpisode(self._world, env_seed, **self._contents)
        self._steps = 0
        return self._observation(), {"events": "", "trajectory": "", "env_seed": env_seed}

    def step(self, action: Action) -> Tuple[Observation, SupportsFloat, bool, bool, Info]:
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        index = int(action)
        terminated = False
        events: str
        moves: int
        if self.actions == "minigrid":
            events, terminated = self.episode.step_action(index)
            moves = 1
        elif index == self.slots:
            events, terminated, moves = "", True, 0
        elif index < self.episode.num_objects:
            events, moves = self.episode.step_object(index)
        else:
            events, moves = "", 0
        self._steps += 1
        truncated = not terminated and self._steps >= self.max_steps
        info = {"events": events, "trajectory": self.episode.trajectory, "moves": moves}
        return self._observation(), 0.0, terminated, truncated, info

    def render(self) -> Union[str, npt.NDArray[np.uint8], None]:
        if self.render_mode == "ansi":
            return self.episode.render_ascii()
        if self.render_mode == "rgb_array":
            data, height, width = self.episode.render_rgb()
            frame: npt.NDArray[np.uint8] = np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3).copy()
            return frame
        return None


class CraftingEnv(GridEnv):
    """The crafting world (alphabet ``WISG``). ``counts`` fixes the wood, iron and gem counts
    (``"W=2,I=1,G=2"`` or ``(2, 1, 2)``); by default each is 1 or 2 as the paper samples them."""

    def __init__(
        self,
        actions: str = "minigrid",
        counts: Union[str, Tuple[int, int, int], None] = None,
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        contents: Dict[str, Any] = {}
        slots: Optional[int] = 1 + 3 * 2
        if counts is not None:
            if not isinstance(counts, str):
                wood, iron, gem = counts
                counts = f"W={wood},I={iron},G={gem}"
            contents["counts"] = counts
            slots = None
        super().__init__("crafting", slots or 1, actions, max_steps, render_mode, contents)
        if slots is None:
            # Fixed counts: exactly as many object actions as objects.
            self.slots = self.episode.num_objects
            if actions == "objects":
                self.action_space = spaces.Discrete(self.slots + 1)
                if max_steps is None:
                    self.max_steps = self.slots + STATION_VISITS + 1


class CollectionEnv(GridEnv):
    """Featured object collection (alphabet ``01BC``). ``objects`` fixes the objects (codes such
    as ``"01C"``); by default five are drawn as the paper samples them."""

    def __init__(
        self,
        actions: str = "minigrid",
        objects: Optional[Sequence[str]] = None,
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        contents: Dict[str, Any] = {} if objects is None else {"objects": list(objects)}
        slots = 5 if objects is None else len(objects)
        super().__init__("collection", slots, actions, max_steps, render_mode, contents)


def default_events(obs: Any, info: Info) -> str:
    """The labelling function of rerl's environments: ``info["events"]``."""
    events: str = info["events"]
    return events


class RegexReward(gymnasium.Wrapper[Dict[str, Any], Any, Any, Any], gymnasium.utils.RecordConstructorArgs):
    """A reward from a fitted ``rerl.Rerl`` model, reward-machine style.

    ``events(obs, info)`` labels each step with the symbols it adds to the trajectory; one DFA
    per regex of the model advances on them (a symbol outside the model's alphabet sends a DFA
    to an extra absorbing state, numbered ``num_states``). With ``mode="terminal"`` the reward
    is 0 until the episode ends (terminated or truncated), then the model's score of the
    trajectory; with ``mode="dense"`` it is the change in the model's degree of match at each
    step (the sum over an episode is the final degree of match less the initial one). The
    observation becomes ``{"obs": the env's observation, "dfa": the DFA states}`` and ``info``
    gains ``dfa_states``, ``rerl_trajectory`` and ``env_reward``.
    """

    def __init__(
        self,
        env: gymnasium.Env[Any, Any],
        model: Rerl,
        events: Callable[[Any, Info], str] = default_events,
        mode: str = "terminal",
    ) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self, model=model, events=events, mode=mode)
        gymnasium.Wrapper.__init__(self, env)
        if mode not in ("terminal", "dense"):
            raise ValueError(f"mode: {mode!r} is neither 'terminal' nor 'dense'")
        self.model = model
        self.events = events
        self.mode = mode
        self.dfas = model.dfas()
        self.observation_space = spaces.Dict(
            {
                "obs": env.observation_space,
                "dfa": spaces.MultiDiscrete([d.num_states + 1 for d in self.dfas]),
            }
        )
        self._states: List[int] = [d.start for d in self.dfas]
        self._trajectory = ""
        self._potential = 0.0

    def _advance(self, symbols: str) -> None:
        if not isinstance(symbols, str):
            raise TypeError(f"events returned {symbols!r}, not a str")
        self._trajectory += symbols
        for i, dfa in enumerate(self.dfas):
            if self._states[i] < dfa.num_states:
                nxt = dfa.advance(self._states[i], symbols)
                self._states[i] = dfa.num_states if nxt is None else nxt

    def _wrap(self, obs: Any, info: Info, env_reward: float) -> Tuple[Dict[str, Any], Info]:
        info = dict(info)
        info["dfa_states"] = tuple(self._states)
        info["rerl_trajectory"] = self._trajectory
        info["env_reward"] = env_reward
        return {"obs": obs, "dfa": np.array(self._states, dtype=np.int64)}, info

    @property
    def dfa_states(self) -> Tuple[int, ...]:
        """The current state of each DFA."""
        return tuple(self._states)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, Any], Info]:
        obs, info = self.env.reset(seed=seed, options=options)
        self._states = [d.start for d in self.dfas]
        self._trajectory = ""
        self._advance(self.events(obs, info))
        if self.mode == "dense":
            self._potential = float(self.model.degree_of_match([self._trajectory])[0])
        return self._wrap(obs, info, 0.0)

    def step(self, action: Any) -> Tuple[Dict[str, Any], SupportsFloat, bool, bool, Info]:
        obs, env_reward, terminated, truncated, info = self.env.step(action)
        self._advance(self.events(obs, info))
        if self.mode == "terminal":
            ended = terminated or truncated
            reward = float(self.model.score([self._trajectory])[0]) if ended else 0.0
        else:
            potential = float(self.model.degree_of_match([self._trajectory])[0])
            reward = potential - self._potential
            self._potential = potential
        wrapped, info = self._wrap(obs, info, float(env_reward))
        return wrapped, reward, terminated, truncated, info


def register_envs() -> None:
    """Registers ``rerl/Crafting-v0`` and ``rerl/Collection-v0`` (once)."""
    for env_id, entry in (("rerl/Crafting-v0", "CraftingEnv"), ("rerl/Collection-v0", "CollectionEnv")):
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=f"rerl.gym:{entry}")
