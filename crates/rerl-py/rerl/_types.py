"""Types shared by the extension's stubs (``_rerl.pyi``) and the package, available at run time.

``StopReason`` is re-exported as ``rerl.StopReason``; the dicts that the extension returns are
typed here as ``TypedDict`` classes.
"""

from typing import List, Literal, Optional, TypedDict

StopReason = Literal["found", "exhausted", "max_cost", "timeout", "memory", "cancelled"]
"""Why a search ended: the synthesizer's ``StopReason`` by its JSON name. ``found`` and
``exhausted`` prove the answer (the cheapest regexes, or all there are); the others name the limit
that came first (``rerl._rerl.STOP_REASONS`` lists them as Rust does; a test holds the two
equal)."""


# The functional form, since one key is the keyword ``from``.
PolishStats = TypedDict(
    "PolishStats",
    {
        "from": int,
        "objective": int,
        "starts": int,
        "moves": int,
        "candidates": int,
        "local_optimum": bool,
        "millis": int,
        "answer": bool,
    },
)
"""``InferStats["polished"]``: the hill climb that polishes an unproven noisy answer: the
objective it started from (``from``) and the least it reached (``objective``), its starts,
improving edits and candidates scored, whether every climb ended where no edit improves it,
its milliseconds, and whether the answer is a regex it reached."""


class InferStats(TypedDict):
    """``InferResult.stats``: the search's statistics."""

    infixes: int
    languages: int
    millis: int
    lower_bound: Optional[int]
    """With ``noise``: the least objective ``cost + noise * errors`` proven (the answer's when
    ``found``); ``None`` without noise tolerance."""
    polished: Optional[PolishStats]
    """With ``noise``, when a limit ended the search unproven: what polishing did (the answer
    is then the best regex found, polished by one-node edits); ``None`` otherwise."""


class Explanation(TypedDict):
    """One member of a fitted ``Rerl``'s posterior (``Rerl.explain``)."""

    regex: str
    cost: int
    weight: float
    errors: int


class TaskInfo(TypedDict):
    """One task of Tables 3 and 5 (``rerl.tasks``)."""

    id: str
    world: str
    regex: str
    description: str
    table: int


class Demos(TypedDict):
    """Demonstrations of a task (``rerl.sample_demos``)."""

    trajectories: List[str]
    labels: List[bool]
    env_seed: int


RefineStop = Literal["all_positive", "budget", "nothing_to_ask", "stopped"]
"""Why ``Rerl.refine`` stopped: every agent trajectory labelled positive, the query budget spent,
nothing left to ask (the agent repeats a trajectory labelled negative, or no demonstration was
given where the model rewards nothing feasible), or stopped (Ctrl-C)."""


class RefineRound(TypedDict):
    """One query of ``Rerl.refine`` (``Refinement.rounds``): where it was asked, its answer, and
    the model before the answer."""

    env_seed: int
    kind: Literal["label", "demonstration"]
    trajectory: Optional[str]
    label: Optional[bool]
    regexes: Optional[List[str]]
    agent: List[Optional[str]]
