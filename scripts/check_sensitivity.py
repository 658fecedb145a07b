#!/usr/bin/env python3
"""A reader's check of docs/SENSITIVITY.md: every verdict recomputed from the records.

Reads experiments/sensitivity.toml, the spec files it names and the records under
experiments/records/, applies the rules the report states (a tie within 1e-9 is no win; a
significant win or loss is a 95% cluster-bootstrap interval of the paired difference above or
below 1e-9; "most", "all", "no advantage"), and compares its verdict rows with the report's
verdict tables. The bootstrap's generator is SplitMix64 seeded as the report seeds it, so the
intervals are the report's own, draw for draw. Standard library only (Python 3.11+).

    python3 scripts/check_sensitivity.py            # compare with docs/SENSITIVITY.md
    python3 scripts/check_sensitivity.py --print    # print the recomputed rows
"""

import json
import math
import struct
import sys
import tomllib
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
M = (1 << 64) - 1
TIE = 1e-9


def fnv_bytes(data, h=0xCBF29CE484222325):
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & M
    return h


def mix(z):
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return z ^ (z >> 31)


def derive_seed(seed, key):
    return mix(((seed + 0x9E3779B97F4A7C15) & M) ^ fnv_bytes(key.encode()))


class SplitMix:
    def __init__(self, state):
        self.state = state

    def below(self, n):
        self.state = (self.state + 0x9E3779B97F4A7C15) & M
        return (mix(self.state) * n) >> 64


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def mark(words):
    return fnv_bytes(b"".join(struct.pack("<Q", w) for w in words))


def num(v):
    return float("nan") if v is None else float(v)


# The claims: (title, figure, measure, world, units, quantifiers), as the report has them.
CLAIMS = [
    ("fig2 crafting", "fig2", "bars", "crafting", ["groups", "tasks"], ["most"]),
    ("fig2 collection", "fig2", "bars", "collection", ["groups", "tasks"], ["most"]),
    ("fig7 crafting", "fig7", "bars", "crafting", ["groups", "tasks"], ["most", "all"]),
    ("fig5", "fig5", "overcooked", None, ["groups"], ["all"]),
    ("fig3", "fig3", "data", None, ["groups"], ["most"]),
    ("fig4 crafting", "fig4", "interactive", "crafting", ["groups", "tasks"], ["most"]),
    ("fig4 collection", "fig4", "interactive", "collection", ["groups", "tasks"], ["no advantage"]),
    ("fig6", "fig6", "bandit", None, ["groups", "last"], ["all"]),
]
UNIT_LABEL = {
    ("groups", "bars"): "per (task, 2N)",
    ("groups", "overcooked"): "per count",
    ("groups", "data"): "per task",
    ("groups", "interactive"): "per (task, labels)",
    ("groups", "bandit"): "per (k, window)",
    ("tasks", "bars"): "per task, pooled",
    ("tasks", "interactive"): "per task, pooled",
    ("last", "bandit"): "per k, last window",
}


def group_name(measure, task, at):
    if at == 0:
        return task
    return {
        "bars": f"{task} 2N={at}",
        "overcooked": f"{at} demonstrations",
        "data": task,
        "interactive": f"{task} {at} labels",
        "bandit": f"{task} window {at}",
    }[measure]


def load(figure, name):
    path = ROOT / "experiments" / "records" / figure / name / "records.jsonl"
    if not path.exists():
        return None
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def bars_obs(m, train, at):
    out = []
    roc = m.get("roc_auc") or []
    for j in range(len(m["ap"])):
        get = lambda v: bits(num(v[j]) if j < len(v) else float("nan"))
        words = [m["test_trajectories"][j], m["test_positives"][j], get(m["ap"]), get(roc), get(m["trapezoid"])]
        out.append((train, (at, j), mark(words), num(m["ap"][j])))
    return out


def values(records, measure, world):
    """(task, at) -> column -> [(cluster, slot, mark, value)]."""
    out = defaultdict(lambda: defaultdict(list))
    for r in records:
        p, m = r["params"], r["metrics"]
        proto = p["protocol"]
        if measure == "bars" and proto == "bars" and p["world"] == world:
            out[(p["task"], 2 * p["n"])][p["model"]["model"]].extend(bars_obs(m, p["train"], 2 * p["n"]))
        elif measure == "overcooked" and proto == "overcooked_rollouts":
            v = num(m["ap"])
            out[("", p["count"])][p["model"]["model"]].append((p["run"], (p["count"], 0), bits(v), v))
        elif measure == "data" and proto == "data_efficiency":
            col = f'{p["model"]["model"]} {p.get("k") or 1}x'
            out[(p["task"], 0)][col].extend(bars_obs(m, p["train"], 0))
        elif measure == "interactive" and proto == "interactive":
            c = p["cell"]
            if c["world"] == world and c["model"]["model"] == "RERL":
                for labels, ap in list(zip(m["train_size"], m["ap"]))[1:]:
                    v = num(ap)
                    out[(c["task"], labels)]["interactive"].append((c["train"], (labels, 0), bits(v), v))
        elif measure == "bandit" and proto == "bandit":
            w = max(m["window"], 1)
            reg = m["regret"]
            for i in range(len(reg) // w):
                v = sum(reg[i * w:(i + 1) * w]) / w
                out[(f'k = {p["k"]}', i + 1)][p["model"]["model"]].append((p["run"], (i + 1, 0), bits(v), v))
    return out


def merged(paper, variant):
    """The variant's values, with the columns it does not run (anywhere) taken from the paper's."""
    runs = {c for cols in variant.values() for c in cols}
    out = defaultdict(lambda: defaultdict(list))
    for g, cols in variant.items():
        for c, obs in cols.items():
            out[g][c] = list(obs)
        for c, obs in paper.get(g, {}).items():
            if c not in runs:
                out[g][c] = list(obs)
    return out


def regroup(vals, unit):
    if unit == "groups":
        return vals
    out = defaultdict(lambda: defaultdict(list))
    if unit == "tasks":
        for (task, at) in sorted(vals):
            for c, obs in sorted(vals[(task, at)].items()):
                out[(task, 0)][c].extend(obs)
        return out
    last = {}
    for task, at in vals:
        last[task] = max(last.get(task, at), at)
    return {g: cols for g, cols in vals.items() if last[g[0]] == g[1]}


def mean(obs):
    vs = [o[3] for o in obs if math.isfinite(o[3])]
    return sum(vs) / len(vs) if vs else None


def distinct(cols, columns):
    marks = defaultdict(list)
    for c in columns:
        for cl, slot, mk, _ in cols.get(c, []):
            marks[(cl, slot)].append(mk)
    seen, kept = set(), []
    for (cl, slot), mk in sorted(marks.items()):
        key = (cl, slot[0], tuple(mk))
        if key not in seen:
            seen.add(key)
            kept.append((cl, slot))
    return kept


def clusters(kept, f):
    by = {}
    for cl, slot in kept:
        v = f(cl, slot)
        if v is not None and math.isfinite(v):
            s, n = by.get(cl, (0.0, 0))
            by[cl] = (s + v, n + 1)
    return [by[k] for k in sorted(by)]


def mean_of(cs):
    s, n = 0.0, 0
    for cs_, cn in cs:
        s += cs_
        n += cn
    return s / n


def resample(cs, rng):
    s, n = 0.0, 0
    for _ in range(len(cs)):
        a, b = cs[rng.below(len(cs))]
        s += a
        n += b
    return s / n


def interval(ours, theirs, spec, key):
    if not ours or (theirs is not None and not theirs):
        return None
    rng = SplitMix(derive_seed(spec["seed"], key))
    stats = []
    for _ in range(spec["replicates"]):
        o = resample(ours, rng)
        stats.append(o - (resample(theirs, rng) if theirs is not None else 0.0))
    stats.sort()
    b = len(stats)
    offset = mean_of(theirs) if theirs is not None else 0.0
    return mean_of(ours) - offset, stats[math.floor(b * 0.025)], stats[max(math.ceil(b * 0.975) - 1, 0)]


def ours_and_rivals(measure, present):
    if measure in ("bars", "overcooked"):
        return "RERL", ["LSTM-LM", "LSTM-CLS"]
    if measure == "data":
        return "RERL 1x", ["LSTM-LM 2x", "LSTM-CLS 2x"]
    if measure == "interactive":
        return "interactive", ["passive"]
    return "RERL", sorted(c for c in present if c != "RERL")


def count(title, measure, vals, unit, reading, spec):
    vals = regroup(vals, unit)
    present = {c for cols in vals.values() for c in cols}
    us, rivals = ours_and_rivals(measure, present)
    sign = -1.0 if measure == "bandit" else 1.0
    tally, sig = [0, 0, 0], [0, 0, 0]
    for g in sorted(vals):
        cols = vals[g]
        ours = mean(cols.get(us, []))
        others = [(c, mean(cols.get(c, []))) for c in rivals]
        if ours is None or any(m is None for _, m in others):
            continue
        best, theirs = max(others, key=lambda cm: sign * cm[1])
        gap = sign * (ours - theirs)
        tally[0 if gap > TIE else 2 if gap < -TIE else 1] += 1
        key = f"{title}/{reading}/{UNIT_LABEL[(unit, measure)]}/{group_name(measure, *g)}"
        a = {(o[0], o[1]): o[3] for o in cols[us]}
        b = {(o[0], o[1]): o[3] for o in cols[best]}
        if measure != "interactive":
            kept = distinct(cols, sorted(cols))
            gaps = clusters(kept, lambda c, s: sign * (a[(c, s)] - b[(c, s)]) if (c, s) in a and (c, s) in b else None)
            i = interval(gaps, None, spec, key)
        else:
            ca = clusters(distinct(cols, [us]), lambda c, s: a.get((c, s)))
            cb = clusters(distinct(cols, [best]), lambda c, s: b.get((c, s)))
            i = interval(ca, cb, spec, key)
        if i is not None and i[1] > TIE:
            sig[0] += 1
        elif i is not None and i[2] < -TIE:
            sig[1] += 1
        else:
            sig[2] += 1
    return tally, sig


def plain(q, won, of):
    if of == 0:
        return "not run"
    if q == "most":
        return "holds" if 2 * won > of else "partly" if 3 * won >= of else "does not"
    if q == "all":
        return "holds" if won == of else "partly" if 2 * won > of else "does not"
    return {"holds": "does not", "does not": "holds"}.get(plain("most", won, of), "partly")


def significant(q, wins, losses, of):
    if of == 0:
        return "not run"
    if q == "most":
        return "holds" if 2 * wins > of and losses == 0 else "partly" if 3 * wins >= of else "does not"
    if q == "all":
        return "holds" if wins == of else "partly" if 2 * wins > of else "does not"
    v = significant("most", wins, losses, of)
    return {"holds": "does not", "does not": "holds"}.get(v, "partly")


def passive(world, wanted):
    out = defaultdict(lambda: defaultdict(list))
    fig2 = values(load("fig2", "paper") or [], "bars", world)
    for g, cols in fig2.items():
        if g in wanted and "RERL" in cols:
            out[g]["passive"] = cols["RERL"]
    return out


def readings(claim, listing):
    title, figure, measure, world, units, quants = claim
    paper = load(figure, "paper")
    if paper is None:
        return
    pv = values(paper, measure, world)
    if measure == "interactive":
        for g, cols in passive(world, set(pv)).items():
            pv[g].update(cols)
    yield "paper (our reading)", pv
    for v in listing["variants"]:
        spec = tomllib.loads((ROOT / "experiments" / v["spec"]).read_text())
        if spec["figure"] != figure:
            continue
        recs = load(spec["figure"], spec["name"])
        if recs is None:
            continue
        vv = values(recs, measure, world)
        if vv:
            yield Path(v["spec"]).stem, merged(pv, vv)


def main():
    listing = tomllib.loads((ROOT / "experiments" / "sensitivity.toml").read_text())
    spec = {"replicates": 2000, "seed": 20210000, **listing.get("bootstrap", {})}
    rows = []
    for claim in CLAIMS:
        title, _, measure, _, units, quants = claim
        for reading, vals in readings(claim, listing):
            for unit in units:
                tally, sig = count(title, measure, vals, unit, reading, spec)
                won = tally[0] + (tally[1] if measure == "data" else 0)
                cells = [reading, UNIT_LABEL[(unit, measure)], "{} / {} / {}".format(*tally), "{} / {} / {}".format(*sig)]
                for q in quants:
                    cells += [plain(q, won, sum(tally)), significant(q, sig[0], sig[1], sum(sig))]
                rows.append((title, cells))
    if "--print" in sys.argv:
        for title, cells in rows:
            print(f"{title} | " + " | ".join(cells))
        return 0
    report = (ROOT / "docs" / "SENSITIVITY.md").read_text()
    section, found = None, defaultdict(list)
    for line in report.splitlines():
        if line.startswith("## "):
            section = line[3:].strip()
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 4 and "/" in cells[2] and cells[1].startswith("per "):
            found[section].append(cells)
    bad = 0
    for title, cells in rows:
        if cells not in found[title]:
            bad += 1
            print(f"MISMATCH {title}: recomputed {cells}")
    total = sum(len(v) for v in found.values())
    print(f"{len(rows)} verdict rows recomputed, {total} in the report, {bad} differ")
    return 1 if bad or total != len(rows) else 0


if __name__ == "__main__":
    sys.exit(main())
