"""rerl: regular expression reward learning.

Exact minimal-cost regex synthesis from positive and negative strings (``infer``), the regex
reward model of equation 1 (``Rerl``), and the paper's gridworlds as gymnasium environments
(``rerl/Crafting-v0``, ``rerl/Collection-v0``, registered on import) with a reward-machine style
wrapper (``rerl.gym.RegexReward``).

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
    Regex,
    Rerl,
    infer,
    infer_file,
    sample_demos,
    tasks,
)
from . import gym

__all__ = [
    "Dfa",
    "GridEpisode",
    "InferResult",
    "Regex",
    "Rerl",
    "gym",
    "infer",
    "infer_file",
    "sample_demos",
    "tasks",
]

gym.register_envs()
