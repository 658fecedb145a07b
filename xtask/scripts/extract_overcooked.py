#!/usr/bin/env python3
"""Extract the 2019 Overcooked-AI human-human trials into JSON Lines.

Run by `cargo xtask data overcooked`; reads the two pandas pickles shipped in the PyPI package
`overcooked-ai==1.1.0` and writes one JSON object per trial and line:

    {"split", "layout_name", "layout" (the original name, e.g. random0), "grid" (rows),
     "worker", "run", "n_timesteps", "score_norm_total",
     "players": [{"player": 0, "events": [[t, "O"], ...], "string": "OPOP..."}, {...}],
     "events": [[t, player, "O"], ...]          (both players, time order, player 0 first),
     "steps": [{"t", "state", "joint_action": [a0, a1]}, ...]}

A state is {"players": [{"position": [x, y], "orientation": [dx, dy], "held": OBJ|null}, ...],
"objects": [OBJ, ...]}; OBJ is {"name": "onion"|"dish"|"soup", "position": [x, y],
"onions": n, "cook_time": c} (the last two for soups only; cook_time counts ticks since the pot
filled, as in the 2019 data). Actions are indices 0..5: north, south, east, west, stay, interact
(the order of overcooked_ai_py's Action.ALL_ACTIONS).

Events are read off each transition: a player that interacts and whose held object changes
produces one event, named by the tile faced: O onion dispenser, D dish dispenser, P pot (onion in,
or soup out with a dish), S serving window, X counter (put down or pick up).
"""

import argparse
import ast
import json
import os
import sys

import pandas as pd

ACTIONS = [(0, -1), (0, 1), (1, 0), (-1, 0), (0, 0), "INTERACT"]


def action_index(a):
    if isinstance(a, str):
        if a.upper() == "INTERACT":
            return 5
        raise ValueError(f"unknown action {a!r}")
    return ACTIONS.index(tuple(a))


def convert_obj(o):
    out = {"name": o["name"], "position": list(o["position"])}
    if o["name"] == "soup":
        _kind, n, cook = o["state"]
        out["onions"] = int(n)
        out["cook_time"] = int(cook)
    return out


def convert_state(s):
    players = []
    for p in s["players"]:
        held = p.get("held_object")
        players.append(
            {
                "position": list(p["position"]),
                "orientation": list(p["orientation"]),
                "held": convert_obj(held) if held else None,
            }
        )
    objects = sorted(
        (convert_obj(o) for o in s["objects"].values()), key=lambda o: tuple(o["position"])
    )
    return {"players": players, "objects": objects}


def held_name(p):
    return p["held"]["name"] if p["held"] else None


def step_events(grid, state, action, next_state):
    """The events of one transition, one entry per player (None when nothing happened)."""
    out = []
    for i, (p, q) in enumerate(zip(state["players"], next_state["players"])):
        ev = None
        if action[i] == 5 and held_name(p) != held_name(q):
            x, y = p["position"]
            dx, dy = p["orientation"]
            tile = grid[y + dy][x + dx]
            if tile in "ODPSX":
                ev = tile
        out.append(ev)
    return out


def trial_record(split, key, rows):
    layout, worker, run = key
    rows = rows.sort_values("cur_gameloop")
    grid = ast.literal_eval(rows["layout"].iloc[0])
    states = [convert_state(ast.literal_eval(s)) for s in rows["state"]]
    next_states = [convert_state(ast.literal_eval(s)) for s in rows["next_state"]]
    actions = [[action_index(a) for a in ast.literal_eval(j)] for j in rows["joint_action"]]
    steps, events = [], []
    players = [{"player": 0, "events": [], "string": ""}, {"player": 1, "events": [], "string": ""}]
    for t, (s, a, ns) in enumerate(zip(states, actions, next_states)):
        steps.append({"t": t, "state": s, "joint_action": a})
        for i, ev in enumerate(step_events(grid, s, a, ns)):
            if ev is not None:
                players[i]["events"].append([t, ev])
                players[i]["string"] += ev
                events.append([t, i, ev])
    return {
        "split": split,
        "layout": str(layout),
        "grid": grid,
        "worker": int(worker),
        "run": str(run),
        "n_timesteps": len(rows),
        "score_norm_total": float(rows["reward_norm_total"].iloc[0]),
        "players": players,
        "events": events,
        "steps": steps,
    }


def find_pickles():
    # find_spec locates the package without running its __init__, which imports gym (not needed
    # here, and absent when the package was installed with --no-deps).
    import importlib.util

    spec = importlib.util.find_spec("overcooked_ai_py")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("overcooked_ai_py is not installed (pip install overcooked-ai==1.1.0)")
    base = os.path.join(list(spec.submodule_search_locations)[0], "data", "human_data")
    return {split: os.path.join(base, f"clean_{split}_trials.pickle") for split in ("train", "test")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--pickle-dir", help="folder holding clean_*_trials.pickle (default: the package's)")
    args = ap.parse_args()
    if args.pickle_dir:
        pickles = {s: os.path.join(args.pickle_dir, f"clean_{s}_trials.pickle") for s in ("train", "test")}
    else:
        pickles = find_pickles()
    os.makedirs(args.out, exist_ok=True)
    for split, path in pickles.items():
        df = pd.read_pickle(path)
        out_path = os.path.join(args.out, f"{split}_trials.jsonl")
        n = 0
        with open(out_path, "w") as f:
            for key, rows in df.groupby(["layout_name", "workerid_num", "run"], sort=True):
                f.write(json.dumps(trial_record(split, key, rows), separators=(",", ":")) + "\n")
                n += 1
        print(f"{split}: {n} trials -> {out_path}", file=sys.stderr)


if __name__ == "__main__":
    main()
