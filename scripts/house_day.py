#!/usr/bin/python3
"""Writes a seeded day of tasks for a designed greenhouse (`cafes.house-tasks/1`).

    scripts/house_day.py GREENHOUSE DESIGN TASKS [--seed N] [-o OUT]

Plants are drawn uniformly over the beds minus the obstacles (rejection sampling in the
house). Of the tasks, 10 % are cooperative (a crew of 2 at 0.3 m), 5 % have a release
time in the first hour and a due time an hour after release plus duration; durations are
whole seconds, 15-45 s (cooperative: 30-60 s). GREENHOUSE and DESIGN are written into the task
list as given, paths relative to OUT's directory.
"""
import argparse
import json
import os
import random


def inside(poly, x, y):
    """Even-odd rule."""
    c = False
    for (x1, y1), (x2, y2) in zip(poly, poly[1:] + poly[:1]):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            c = not c
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("greenhouse")
    ap.add_argument("design")
    ap.add_argument("tasks", type=int)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    out_dir = os.path.dirname(os.path.abspath(a.output))
    with open(os.path.join(out_dir, a.greenhouse)) as f:
        g = json.load(f)
    rng = random.Random(a.seed)
    beds = [b["polygon_m"] for b in g["beds"]]
    obstacles = [o["polygon_m"] for o in g.get("obstacles") or []]
    tasks = []
    while len(tasks) < a.tasks:
        x, y = rng.uniform(0, g["length_m"]), rng.uniform(0, g["width_m"])
        if not any(inside(b, x, y) for b in beds) or any(inside(o, x, y) for o in obstacles):
            continue
        t = {"id": "t%04d" % (len(tasks) + 1), "x_m": round(x, 3), "y_m": round(y, 3)}
        kind = rng.random()
        if kind < 0.10:
            t["duration_s"] = rng.randint(30, 60)
            t["crew"] = 2
            t["separation_m"] = 0.3
        else:
            t["duration_s"] = rng.randint(15, 45)
        if 0.10 <= kind < 0.15:
            t["release_s"] = rng.randint(0, 3600)
            t["due_s"] = t["release_s"] + t["duration_s"] + 3600
        tasks.append(t)
    doc = {"format": "cafes.house-tasks/1",
           "name": os.path.splitext(os.path.basename(a.output))[0],
           "greenhouse": a.greenhouse, "design": a.design, "tasks": tasks,
           "options": {"time_limit_s": 30, "seed": a.seed}}
    with open(a.output, "w") as f:
        f.write(json.dumps(doc, indent=None, separators=(", ", ": ")).replace('{"id"', '\n  {"id"') + "\n")


if __name__ == "__main__":
    main()
