#!/usr/bin/env python3
"""How repetitive is a rendered world? Facade variety along the route (docs/learning.md).

Reads <dataset>/world/scene.json (written by `janus generate`), takes every building whose
centre lies within --lateral metres of the route, and gives it a facade signature: material,
shop front or not, number of floors, window grid, and its colour quantised to --hue-bins hue
bins x 3 lightness bins. Prints per 100 m of route the number of street buildings and of
distinct signatures, and the share of buildings whose signature occurs again more than
--repeat-gap metres away along the route (a place that looks like another place).

  python3 scripts/facade_variety.py out/paper/dataset [--lateral 25] [--hue-bins 8] [--colour-only]

With --matches (a `janus match` matches.csv of that dataset) and --query / --reference
(traverse/camera), it also bins the queries by the local variety ahead of each query (distinct
signatures among the street buildings 0 to --ahead metres ahead of it along the route, what
its front camera sees) into terciles and prints the recall at --radius metres per bin
beside the chance level of a random reference frame:

  python3 scripts/facade_variety.py out/paper/dataset --matches matches.csv \
      --query query_summer/front --reference reference/rear [--radius 30] [--ahead 60]
"""
import argparse
import colorsys
import csv
import json
import math
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--lateral", type=float, default=25.0)
    ap.add_argument("--hue-bins", type=int, default=8)
    ap.add_argument("--repeat-gap", type=float, default=100.0)
    ap.add_argument("--window", type=float, default=100.0)
    ap.add_argument("--colour-only", action="store_true",
                    help="signature = quantised colour alone (what a colour descriptor sees)")
    ap.add_argument("--matches", help="matches.csv of `janus match` on this dataset: recall per variety bin")
    ap.add_argument("--query", help="query traverse/camera of --matches")
    ap.add_argument("--reference", help="reference traverse/camera of --matches")
    ap.add_argument("--radius", type=float, default=30.0)
    ap.add_argument("--ahead", type=float, default=60.0)
    a = ap.parse_args()
    if a.matches and not (a.query and a.reference):
        print("facade_variety: --matches needs --query and --reference (traverse/camera)", file=sys.stderr)
        return 2
    path = a.dataset.rstrip("/") + "/world/scene.json"
    try:
        with open(path) as f:
            scene = json.load(f)
        route = [(p["distance_m"], p["xy"][0], p["xy"][1]) for p in scene["route"]]
        objects = scene["objects"]
    except (OSError, ValueError, KeyError, TypeError, IndexError) as e:
        print(f"facade_variety: {path}: {e}", file=sys.stderr)
        return 2
    buildings = []
    for o in objects:
        if o.get("type") != "building":
            continue
        x, y = o["world_from_object"]["t"][0], o["world_from_object"]["t"][1]
        best = min(route, key=lambda r: (r[1] - x) ** 2 + (r[2] - y) ** 2)
        lateral = math.hypot(best[1] - x, best[2] - y)
        if lateral > a.lateral:
            continue
        p = o.get("params", {})
        r, g, b = o["color"]
        h, l, _ = colorsys.rgb_to_hls(r, g, b)
        sig = (o.get("material"), int(p.get("shop_front", 0)), int(p.get("floors", 0)),
               int(p.get("window_rows", 0)), int(p.get("window_cols", 0)),
               int(h * a.hue_bins) % a.hue_bins, min(2, int(l * 3)))
        if a.colour_only:
            sig = sig[-2:]
        buildings.append((best[0], sig))
    if not buildings:
        print(f"facade_variety: {path}: no building within {a.lateral} m of the route", file=sys.stderr)
        return 2
    begin, end = scene.get("drive_begin_m", route[0][0]), scene.get("drive_end_m", route[-1][0])
    inside = [bd for bd in buildings if begin <= bd[0] <= end]
    windows = []
    s = begin
    while s + a.window <= end + 1e-9:
        w = [sig for d, sig in inside if s <= d < s + a.window]
        windows.append((len(w), len(set(w))))
        s += a.window
    repeated = sum(1 for d, sig in inside
                   if any(sig == sig2 and abs(d - d2) > a.repeat_gap for d2, sig2 in inside))
    n = len(windows)
    print(f"{path}: route {begin:.0f}-{end:.0f} m, {len(inside)} street buildings "
          f"(centre within {a.lateral:.0f} m of the route), {len(set(s for _, s in inside))} distinct signatures")
    print(f"per {a.window:.0f} m: buildings {sum(w[0] for w in windows) / n:.1f}, "
          f"distinct signatures {sum(w[1] for w in windows) / n:.1f} "
          f"(min {min(w[1] for w in windows)}, max {max(w[1] for w in windows)})")
    print(f"buildings whose signature occurs again more than {a.repeat_gap:.0f} m away: "
          f"{repeated} of {len(inside)} ({repeated / len(inside):.2f})")
    if a.matches:
        return binned_recall(a, inside)
    return 0


def read_poses(dataset, traverse):
    """[(distance_m, x, y)] per frame of a traverse's poses.csv."""
    path = f"{dataset.rstrip('/')}/{traverse}/poses.csv"
    with open(path, newline="") as f:
        return [(float(r["distance_m"]), float(r["x"]), float(r["y"])) for r in csv.DictReader(f)]


def binned_recall(a, inside):
    try:
        qt, rt = a.query.split("/")[0], a.reference.split("/")[0]
        qposes, rposes = read_poses(a.dataset, qt), read_poses(a.dataset, rt)
        with open(a.matches, newline="") as f:
            matches = [(int(r["query"]), int(r["match"])) for r in csv.DictReader(f)]
        with open(a.dataset.rstrip("/") + f"/{qt}/traverse.yaml") as f:
            backward = any(line.split(":", 1)[1].strip() == "backward"
                           for line in f if line.startswith("direction:"))
    except (OSError, ValueError, KeyError, IndexError) as e:
        print(f"facade_variety: {e}", file=sys.stderr)
        return 2
    step = -1.0 if backward else 1.0
    rows = []
    for q, m in matches:
        if not 0 <= q < len(qposes):
            print(f"facade_variety: {a.matches}: query {q} is not a frame of {qt}", file=sys.stderr)
            return 2
        d, x, y = qposes[q]
        lo, hi = sorted((d, d + step * a.ahead))
        variety = len(set(sig for bd, sig in inside if lo <= bd <= hi))
        hit = 0 <= m < len(rposes) and math.hypot(rposes[m][1] - x, rposes[m][2] - y) <= a.radius
        within = sum(1 for _, rx, ry in rposes if math.hypot(rx - x, ry - y) <= a.radius)
        rows.append((variety, hit, within / len(rposes)))
    rows.sort(key=lambda r: r[0])
    n = len(rows)
    print(f"{a.matches}: recall@{a.radius:.0f}m by distinct signatures 0-{a.ahead:.0f} m ahead of the query "
          f"({n} queries, terciles)")
    print("variety | queries | recall | chance")
    for k in range(3):
        part = rows[k * n // 3:(k + 1) * n // 3]
        if not part:
            continue
        print(f"{part[0][0]}-{part[-1][0]} | {len(part)} | {sum(r[1] for r in part) / len(part):.3f} | "
              f"{sum(r[2] for r in part) / len(part):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
