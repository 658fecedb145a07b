"""The Q-learning example runs and prints its table (a short run; the README has the full one)."""

import pathlib
import subprocess
import sys

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "q_learning_crafting.py"


def test_q_learning_example_runs() -> None:
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), "--tasks", "c5", "--envs", "2", "--episodes", "60", "--refine-envs", "1"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout
    lines = out.splitlines()
    assert lines[0].startswith("| task | intent |") and "| labels asked |" in lines[0]
    assert lines[2].startswith("| c5 | `(WI\\|IW)SGG*` | `")
    assert "within 5 points of the true-reward agent on" in out and "with refinement" in out
