"""rerl: regular expression reward learning.

Exact minimal-cost regex synthesis from positive and negative strings (``infer``), the regex
reward model of equation 1 (``Rerl``; a fit that a search limit ends before any regex raises
``SearchLimit``, whose ``stop_reason`` names the limit; ``Rerl.refine`` refines it with a
labeler's answers about the optimal agent's trajectories, and ``act`` gives that agent's
trajectory), and the paper's gridworlds as gymnasium environments (``rerl/Crafting-v0``,
``rerl/Collection-v0``, registered on import) with a reward-machine style wrapper
(``rerl.gym.RegexReward``). The package is typed (``py.typed``, the
extension's stubs in ``_rerl.pyi``).

>>> import rerl
>>> res = rerl.infer(["0", "00"], ["", "1"], cost="table2")
>>> res.found, res.regex, res.cost
(True, '00?', 65)
>>> rerl.Regex("(W|I)G*").matches("WGG")
True
"""

from ._rerl import (
    Dfa,
    GridEpisode,
    InferResult,
    Refinement,
    Regex,
    Rerl,
    SearchLimit,
    act,
    infer,
    infer_file,
    sample_demos,
    tasks,
)
from ._types import RefineRound, RefineStop, StopReason
from . import gym

__all__ = [
    "Dfa",
    "GridEpisode",
    "InferResult",
    "RefineRound",
    "RefineStop",
    "Refinement",
    "Regex",
    "Rerl",
    "SearchLimit",
    "StopReason",
    "act",
    "gym",
    "infer",
    "infer_file",
    "sample_demos",
    "tasks",
]

gym.register_envs()
