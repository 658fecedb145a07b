"""Types of the extension module ``rerl._rerl`` (crates/rerl-py/src), for type checkers.

Everything the module exports is here; ``tests/test_stubs.py`` holds the names equal to the
module's at run time. The last part, ``_testing``, is private: rerl's own test hooks.
"""

from os import PathLike
from types import ModuleType
from typing import Callable, ClassVar, Final, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

from ._types import Demos, Explanation, InferStats, RefineRound, RefineStop, StopReason, TaskInfo

_Path = Union[str, PathLike[str]]

SIZE: Final[int]
"""Side of a gridworld, outer walls included (rerl-envs' ``SIZE``)."""

STATION_VISITS: Final[int]
"""Station visits that count in one crafting episode (rerl-envs' ``DEFAULT_STATION_VISITS``)."""

ACTIONS: Final[Tuple[str, ...]]
"""MiniGrid's seven actions by name, in MiniGrid's order (rerl-envs' ``Action::ALL``)."""

STOP_REASONS: Final[Tuple[StopReason, ...]]
"""Every ``StopReason`` name, in the order of the synthesizer's enum."""

class SearchLimit(RuntimeError):
    """A search limit (``timeout``, ``max_cost``, the memory limit) ended a fit before it found
    any regex; ``stop_reason`` names it. Ctrl-C raises ``KeyboardInterrupt`` instead."""

    stop_reason: StopReason

@final
class InferResult:
    """The result of ``infer``: the cheapest consistent regexes, why the search stopped, and its
    statistics (the fields of ``rerl infer --json``)."""

    @property
    def found(self) -> bool: ...
    @property
    def regex(self) -> Optional[str]: ...
    @property
    def cost(self) -> Optional[int]: ...
    @property
    def errors(self) -> Optional[int]:
        """The examples the best regex misclassifies, repeats counted (0 without ``noise``)."""
        ...
    @property
    def objective(self) -> Optional[int]:
        """With ``noise``, what the search minimises: ``cost + noise * errors`` (else ``None``)."""
        ...
    @property
    def solutions(self) -> List[Tuple[str, int]]: ...
    @property
    def stop_reason(self) -> StopReason: ...
    @property
    def stats(self) -> InferStats: ...

def infer(
    positive: Sequence[str],
    negative: Sequence[str],
    *,
    cost: str = "table2",
    top_k: int = 1,
    alphabet: Optional[str] = None,
    timeout: Optional[float] = 60.0,
    max_cost: Optional[int] = None,
    noise: Optional[float] = None,
) -> InferResult:
    """The cheapest regexes that accept every ``positive`` and reject every ``negative`` string.
    ``noise`` is a whole number of cost units (``200`` or ``200.0``)."""

def infer_file(
    path: _Path,
    *,
    format: Optional[str] = None,
    cost: str = "table2",
    top_k: int = 1,
    alphabet: Optional[str] = None,
    timeout: Optional[float] = 60.0,
    max_cost: Optional[int] = None,
    noise: Optional[float] = None,
) -> InferResult:
    """``infer`` on an example file (``lines``, ``sections``, ``jsonl``; detected when ``None``)."""

@final
class Dfa:
    """A minimal complete DFA (states ``0..num_states``)."""

    @property
    def num_states(self) -> int: ...
    @property
    def start(self) -> int: ...
    @property
    def alphabet(self) -> str: ...
    def advance(self, state: int, symbols: str) -> Optional[int]: ...
    def is_accepting(self, state: int) -> bool: ...
    def is_dead(self, state: int) -> bool: ...
    def distance_to_accept(self, state: int) -> Optional[int]: ...
    def matches(self, s: str) -> bool: ...
    def to_dot(self) -> str: ...

@final
class Regex:
    """A regex in the paper's notation, with its minimal DFA over ``alphabet``."""

    def __init__(self, text: str, alphabet: Optional[str] = None) -> None: ...
    def matches(self, s: str) -> bool: ...
    def cost(self, cost: str = "table2") -> int: ...
    @property
    def alphabet(self) -> str: ...
    def dfa(self) -> Dfa: ...
    def to_dot(self) -> str: ...
    def __eq__(self, other: object) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]

@final
class Rerl:
    """RERL (equation 1): the ``k`` cheapest regexes consistent with labelled trajectories."""

    def __init__(
        self,
        *,
        cost: str = "table4",
        k: int = 1,
        alphabet: Optional[str] = None,
        timeout: Optional[float] = 60.0,
        max_cost: Optional[int] = None,
        noise: Optional[float] = None,
        universe: Optional[Sequence[str]] = None,
        threads: Optional[int] = None,
    ) -> None: ...
    def fit(self, trajectories: Sequence[str], labels: Sequence[bool]) -> Rerl:
        """Raises ``SearchLimit`` when a limit ends the search before any regex."""
    def refine(
        self,
        labeler: Callable[[str], bool],
        *,
        world: str = "crafting",
        env_seeds: Sequence[int],
        max_queries: int = 8,
        demonstrate: Optional[Callable[[int], Optional[str]]] = None,
        show: Optional[int] = None,
    ) -> Refinement:
        """Refines the model on its demonstrations plus ``labeler``'s labels of the optimal
        agent's trajectories in the environments of ``env_seeds`` (rerl-reward's ``refine``);
        ``demonstrate(env_seed)`` is asked where the model rewards nothing feasible (without
        it such environments are skipped, and not counted against ``max_queries``). With
        ``show=k``, the first environment and ``k`` of the others are shown, chosen after the
        first fit by the model's own agent (``RefineOptions.show`` in rerl-reward: where it would do nothing, then
        where it does something new); ``Refinement.env_seeds`` names them. An exception from a
        callable leaves the model unchanged."""
    @property
    def demonstrations(self) -> Optional[List[Tuple[str, bool]]]:
        """The labelled trajectories of the last fit or refinement; ``None`` when made from
        regexes."""
    @property
    def stop_reason(self) -> Optional[StopReason]: ...
    def score(self, trajectories: Sequence[str]) -> npt.NDArray[np.float64]: ...
    def degree_of_match(self, trajectories: Sequence[str]) -> npt.NDArray[np.float64]: ...
    @property
    def regexes(self) -> List[str]: ...
    @property
    def alphabet(self) -> str: ...
    def explain(self) -> List[Explanation]: ...
    def dfas(self) -> List[Dfa]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Rerl: ...
    def __reduce__(self) -> Tuple[Callable[[str], Rerl], Tuple[str]]: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def load(path: _Path) -> Rerl: ...
    @staticmethod
    def from_regexes(
        regexes: Sequence[str], *, cost: str = "table4", alphabet: Optional[str] = None
    ) -> Rerl: ...

@final
class Refinement:
    """The result of ``Rerl.refine``."""

    @property
    def queries(self) -> List[Tuple[str, bool]]:
        """The answers in order: ``(trajectory, label)`` per label, ``(trajectory, True)`` per
        demonstration given."""
    @property
    def rounds(self) -> List[RefineRound]: ...
    @property
    def stop_reason(self) -> RefineStop: ...
    @property
    def regexes(self) -> Optional[List[str]]: ...
    @property
    def agent(self) -> List[Optional[str]]:
        """The refined model's agent trajectory in each environment (``None``: nothing feasible
        is rewarded there)."""
    @property
    def env_seeds(self) -> List[int]: ...

def act(model: Rerl, *, world: str = "crafting", seed: int) -> Optional[str]:
    """The trajectory the optimal agent on ``model``'s reward takes in the environment of
    ``seed`` (rerl-reward's ``act_model``), or ``None`` when it rewards nothing feasible."""

@final
class GridEpisode:
    """One episode of a crafting or collection environment of rerl-envs."""

    def __init__(
        self,
        world: str,
        seed: int,
        *,
        counts: Optional[str] = None,
        objects: Optional[Sequence[str]] = None,
    ) -> None: ...
    def step_action(self, action: int) -> Tuple[str, bool]:
        """The event (``""`` or an object's code) and whether the action was ``done``."""
    def step_object(self, object: int) -> Tuple[str, int]:
        """The event and the number of MiniGrid actions taken."""
    def observation(self) -> bytes:
        """``SIZE * SIZE * 3`` bytes, ``[y][x][channel]``."""
    @property
    def trajectory(self) -> str: ...
    @property
    def steps(self) -> int: ...
    @property
    def num_objects(self) -> int: ...
    @property
    def alphabet(self) -> str: ...
    def objects(self) -> List[Tuple[str, int, int, bool]]:
        """``(code, x, y, collected)`` for each object."""
    def trajectories(self) -> List[str]: ...
    def is_feasible(self, trajectory: str) -> bool: ...
    def render_ascii(self) -> str: ...
    def render_rgb(self) -> Tuple[bytes, int, int]:
        """``(rgb bytes, height, width)``."""

def tasks() -> List[TaskInfo]: ...
def sample_demos(task: str, n: int, seed: int) -> Demos: ...

# Private: the test hooks of rerl's own tests (the submodule `rerl._rerl._testing`).
class _Testing(ModuleType):
    @staticmethod
    def panic() -> None: ...
    @staticmethod
    def panic_in_worker() -> None: ...

_testing: _Testing
