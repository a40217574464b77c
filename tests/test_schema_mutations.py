#!/usr/bin/python3
"""The loaders refuse what the schemas refuse.

Every input format (a schema in data/schemas/ whose documents the program reads) is
exercised on bundled documents and on seeded mutations of them: an unknown key in an
object, a value of the wrong type, a required key removed, a number just outside the
range its schema allows, and a user annotation (an `x-` key, which both sides accept).
Each mutated document is validated against its closed schema and read by the command
that loads it. Where the schema refuses, the command must exit 2 (bad input) and name
the JSON path; where the schema accepts an annotation, the command must not refuse it.
A command never exits 3 (internal error). A disagreement is a bug in the schema or the
loader. Every schema must be listed here as an input, an output or a message format, so a
new format cannot be forgotten.

    test_schema_mutations.py --source DIR --build DIR [--seed N] [--per-document N]
"""
import argparse
import copy
import json
import os
import random
import subprocess
import sys
import tempfile

import jsonschema

OUTPUT_FORMATS = {"cafes.calibration", "cafes.design", "cafes.sag", "cafes.scale", "cafes.simulation",
                  "cafes.verification", "cafes.twin-log", "cafes.execute-log", "cafes.house-schedule"}
# (a design is both: cafes design writes it, cafes plan-house reads it)
INPUT_FORMATS = {"cafes.rig", "cafes.scenario", "cafes.schedule", "cafes.greenhouse", "cafes.loads",
                 "cafes.house-tasks", "cafes.design"}
# read from a connection, not from a file: its parser is tested with the transports
# (tests/test_control.cpp), not mutated here
MESSAGE_FORMATS = {"cafes.control-message"}


def leaves(doc, path=()):
    """(path, value) of every value in a document, containers included, root excluded."""
    items = doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(doc, list) else []
    for k, v in items:
        if isinstance(k, str) and k.startswith("x-"):
            continue
        yield path + (k,), v
        yield from leaves(v, path + (k,))


def get(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def json_path(path):
    return "$" + "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path)


def parent(where):
    """The JSON path of the object or array holding `where`."""
    cut = max(where.rfind("."), where.rfind("["))
    return where[:cut] if cut > 1 else "$"


def resolve(schema, store, base):
    """The schema with a $ref to another file replaced by that file's schema."""
    while isinstance(schema, dict) and "$ref" in schema:
        ref = schema["$ref"]
        base = store[ref.split("#")[0] or base]
        schema = base
    return schema, base


def subschemas(schema, store, base, path, doc):
    """Every subschema that constrains the value at `path` of `doc` (the branches of
    oneOf/anyOf/allOf/if-then included, whether or not they apply)."""
    out = []
    todo = [(schema, base, 0)]
    while todo:
        s, b, depth = todo.pop()
        s, b = resolve(s, store, b)
        if not isinstance(s, dict):
            continue
        for key in ("oneOf", "anyOf", "allOf"):
            todo += [(x, b, depth) for x in s.get(key, [])]
        for key in ("then", "else"):
            if key in s:
                todo.append((s[key], b, depth))
        if depth == len(path):
            out.append(s)
            continue
        k = path[depth]
        if isinstance(k, int):
            if "items" in s:
                todo.append((s["items"], b, depth + 1))
        elif k in s.get("properties", {}):
            todo.append((s["properties"][k], b, depth + 1))
    return out


def out_of_range(subs, value):
    """A number just outside a range some subschema sets for this value, or None."""
    for s in subs:
        integer = s.get("type") == "integer" or (isinstance(s.get("type"), list) and "integer" in s["type"])
        step = 1 if integer or isinstance(value, int) and not isinstance(value, bool) else None
        if "minimum" in s:
            return s["minimum"] - (step or max(1e-3, abs(s["minimum"]) * 1e-3))
        if "exclusiveMinimum" in s:
            return s["exclusiveMinimum"] - (0 if step is None else step - 1)
        if "maximum" in s:
            return s["maximum"] + (step or max(1e-3, abs(s["maximum"]) * 1e-3))
        if "exclusiveMaximum" in s:
            return s["exclusiveMaximum"]
    return None


def wrong_type(value):
    if isinstance(value, bool):
        return "true"
    if isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, str):
        return 7
    if isinstance(value, list):
        return {"0": value[0]} if value else {}
    if isinstance(value, dict):
        return [value]
    return None


def mutations(doc, schema, store, base, rng, count):
    """(kind, JSON path, mutated document) drawn with `rng`."""
    places = list(leaves(doc))
    objects = [()] + [p for p, v in places if isinstance(v, dict)]
    out = []
    for _ in range(count):
        kind = rng.choice(["unknown key", "wrong type", "missing key", "out of range", "annotation"])
        d = copy.deepcopy(doc)
        if kind in ("unknown key", "annotation"):
            p = rng.choice(objects)
            target = get(d, p)
            keys = [k for k in target if not k.startswith("x-")]
            if kind == "annotation":
                name = "x-note"
            elif keys and rng.random() < 0.7:  # a typo of a defined key
                k = rng.choice(keys)
                i = rng.randrange(len(k))
                name = k[:i] + k[i + 1:] if len(k) > 1 else k + k
            else:
                name = "unexpected_" + str(rng.randrange(1000))
            if name in target:
                continue
            target[name] = rng.choice([1, "text", True, 0.5])
            out.append((kind, json_path(p + (name,)), d))
        elif kind == "wrong type":
            p, v = rng.choice(places)
            w = wrong_type(v)
            if w is None:
                continue
            get(d, p[:-1])[p[-1]] = w
            out.append((kind, json_path(p), d))
        elif kind == "missing key":
            p = rng.choice(objects)
            required = set()
            for s in subschemas(schema, store, base, p, doc):
                required |= set(s.get("required", []))
            present = sorted(k for k in required if k in get(d, p))
            if not present:
                continue
            k = rng.choice(present)
            del get(d, p)[k]
            out.append((kind, json_path(p + (k,)), d))
        else:
            numeric = [(p, v) for p, v in places if isinstance(v, (int, float)) and not isinstance(v, bool)]
            rng.shuffle(numeric)
            for p, v in numeric:
                w = out_of_range(subschemas(schema, store, base, p, doc), v)
                if w is not None:
                    get(d, p[:-1])[p[-1]] = w
                    out.append((kind, json_path(p), d))
                    break
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--per-document", type=int, default=12)
    a = ap.parse_args()
    src, cafes = a.source, os.path.join(a.build, "cafes")
    schema_dir = os.path.join(src, "data", "schemas")
    store, by_format, problems = {}, {}, []
    for f in sorted(os.listdir(schema_dir)):
        if f.endswith(".schema.json"):
            with open(os.path.join(schema_dir, f), encoding="utf-8") as fh:
                s = json.load(fh)
            store[f] = s
            store[s.get("$id", f)] = s
            name = s.get("x-cafes-lines", s.get("properties", {}).get("format", {}).get("const", f)).split("/")[0]
            by_format[name] = (f, s)
            if name not in INPUT_FORMATS | OUTPUT_FORMATS | MESSAGE_FORMATS:
                problems.append(f"{f}: {name} is listed neither as an input, an output nor a message format here")
    for name in sorted(INPUT_FORMATS - set(by_format)):
        problems.append(f"no schema for the input format {name}")

    def load(path):
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)

    work = tempfile.mkdtemp(prefix="cafes-mutations-")
    lab = load(os.path.join(src, "data", "scenarios", "mixed-mode-lab.json"))
    lab["rig"] = load(os.path.join(src, "data", "scenarios", lab["rig"]))  # inline: mutations reach the rig too
    lab_path = os.path.join(work, "lab.json")
    with open(lab_path, "w", encoding="utf-8") as fh:
        json.dump(lab, fh)
    schedule_path = os.path.join(work, "lab-schedule.json")
    r = subprocess.run([cafes, "plan", lab_path, "-o", schedule_path, "--effort", "0.05", "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        print(f"planning the lab scenario failed (exit {r.returncode}): {r.stderr}", file=sys.stderr)
        return 1
    rig40 = os.path.join(src, "data", "rigs", "greenhouse-40m.json")

    # (format, bundled document, command reading DOC)
    cases = [("cafes.rig", load(os.path.join(src, "data", "rigs", f)), [cafes, "sag", "DOC", "--at", "0.5"])
             for f in ("epfl-1.5m.json", "greenhouse-12m.json")]
    cases += [
        ("cafes.loads", load(os.path.join(src, "data", "loads", "greenhouse-40m.json")), [cafes, "sag", rig40, "--loads", "DOC"]),
        ("cafes.scenario", lab, [cafes, "verify", "DOC", schedule_path]),
        ("cafes.schedule", load(schedule_path), [cafes, "verify", lab_path, "DOC"]),
        ("cafes.greenhouse", load(os.path.join(src, "data", "greenhouses", "tunnel-4x2.json")),
         [cafes, "design", "DOC", "-o", os.path.join(work, "design.json"), "--quiet"]),
    ]
    # A small day on the tunnel house (greenhouse inline: mutations reach it too), and the
    # same day reading the mutated design.
    tunnel = load(os.path.join(src, "data", "greenhouses", "tunnel-4x2.json"))
    tunnel_design = os.path.join(work, "tunnel-design.json")
    r = subprocess.run([cafes, "design", os.path.join(src, "data", "greenhouses", "tunnel-4x2.json"), "-o",
                        tunnel_design, "--quiet"], capture_output=True, text=True)
    if r.returncode != 0:
        print(f"designing the tunnel house failed (exit {r.returncode}): {r.stderr}", file=sys.stderr)
        return 1
    tasks = [{"id": f"t{k}", "x_m": 0.5 + 0.5 * k, "y_m": 1.2, "duration_s": 20} for k in range(6)]
    tasks[1].update({"crew": 2, "separation_m": 0.3})
    tasks[2].update({"release_s": 30, "due_s": 400, "payload_kg": 0})
    day = {"format": "cafes.house-tasks/1", "name": "tunnel-day", "description": "six plants on the tunnel house",
           "greenhouse": tunnel, "design": tunnel_design, "tasks": tasks,
           "options": {"effort": 0.05, "time_limit_s": 10, "seed": 1}}
    day_path = os.path.join(work, "day.json")
    with open(day_path, "w", encoding="utf-8") as fh:
        json.dump(dict(day, design=os.path.join(work, "doc.json")), fh)
    house_out = os.path.join(work, "house.json")
    cases += [
        ("cafes.house-tasks", day, [cafes, "plan-house", "DOC", "-o", house_out]),
        ("cafes.design", load(tunnel_design), [cafes, "plan-house", day_path, "-o", house_out]),
    ]
    for name in sorted(INPUT_FORMATS - {c[0] for c in cases}):
        problems.append(f"{name}: no document and command to mutate here")

    rng = random.Random(a.seed)
    counts = {}
    for fmt, doc, command in cases:
        f, schema = by_format[fmt]
        validator = jsonschema.Draft202012Validator(schema, resolver=jsonschema.RefResolver.from_schema(schema, store=store))
        for kind, where, d in [("unmodified", "$", doc)] + mutations(doc, schema, store, f, rng, a.per_document):
            path = os.path.join(work, "doc.json")
            with open(path, "w", encoding="utf-8") as fh:
                json.dump(d, fh)
            errors = list(validator.iter_errors(d))
            r = subprocess.run([path if x == "DOC" else x for x in command], capture_output=True, text=True, timeout=120)
            what = f"{fmt} {kind} at {where}"
            counts[kind] = counts.get(kind, 0) + 1
            if r.returncode == 3 or r.returncode < 0:
                problems.append(f"{what}: exit {r.returncode}: {r.stderr.strip()[:300]}")
            elif errors and r.returncode != 2:
                problems.append(f"{what}: the schema refuses it ({errors[0].message[:200]}) but the command exits "
                                f"{r.returncode}")
            elif errors and (where if kind in ("unknown key", "out of range") else parent(where)) not in r.stderr:
                # a wrong type may be reported at the value or at the object holding it, a
                # missing key of one of several alternatives at its object
                problems.append(f"{what}: refused, but the message does not name {where}: {r.stderr.strip()[:300]}")
            elif not errors and kind in ("unmodified", "annotation") and r.returncode == 2:
                problems.append(f"{what}: the schema accepts it but the command refuses it: {r.stderr.strip()[:300]}")
            # the schema accepting a mutation the loader refuses is fine: the loader checks
            # more than a schema can say (cross-references, positions inside the span)
    print(f"{sum(counts.values())} documents: " + ", ".join(f"{k} {n}" for k, n in sorted(counts.items())))
    if problems:
        print("\n".join(["FAILED:"] + problems), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
