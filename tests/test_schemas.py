#!/usr/bin/python3
"""Validates every document against its closed JSON Schema.

The schemas are every data/schemas/*.schema.json; each names its format in
`properties.format.const`, and every object it describes that lists properties closes
itself with `additionalProperties: false` (checked here). The documents are every JSON
file under data/ (the bundled inputs) and, with --outputs DIR, every JSON file and every
JSON value on a captured standard output (`*.stdout`) under DIR — the outputs of the
commands the documentation runs (tests/test_readme.py). A document is matched to its
schema by its `format`; a document without a known format fails, and so does a schema
that no document exercises. New formats and new outputs join by being there.
"""
import argparse
import json
import os
import sys

import jsonschema

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
SUBSCHEMA_LISTS = ("allOf", "anyOf", "oneOf", "prefixItems")
SUBSCHEMA_MAPS = ("properties", "patternProperties", "$defs", "dependentSchemas")
SUBSCHEMA_ONE = ("items", "not", "if", "then", "else", "additionalProperties", "contains", "propertyNames")


def walk(node, path):
    """(path, subschema) of every subschema."""
    if not isinstance(node, dict):
        return
    yield path, node
    for k in SUBSCHEMA_ONE:
        if isinstance(node.get(k), dict):
            yield from walk(node[k], f"{path}/{k}")
    for k in SUBSCHEMA_LISTS:
        for i, s in enumerate(node.get(k, [])):
            yield from walk(s, f"{path}/{k}/{i}")
    for k in SUBSCHEMA_MAPS:
        for name, s in node.get(k, {}).items():
            yield from walk(s, f"{path}/{k}/{name}")


def is_object_type(node):
    t = node.get("type")
    return t == "object" or (isinstance(t, list) and "object" in t)


def schema_rule_problems(name, schema):
    out = []
    if schema.get("$schema") != SCHEMA_DIALECT:
        out.append(f"{name}: $schema must be {SCHEMA_DIALECT}")
    lines = schema.get("x-cafes-lines")
    fmt = lines if lines is not None else schema.get("properties", {}).get("format", {}).get("const")
    if not isinstance(fmt, str) or not fmt.startswith("cafes."):
        out.append(f"{name}: properties.format.const (or x-cafes-lines) must name the format (cafes.<name>/<version>)")
    if lines is None and "format" not in schema.get("required", []):
        out.append(f"{name}: `format` must be required")
    for path, node in walk(schema, "#"):
        if is_object_type(node) and "properties" in node and node.get("additionalProperties") is not False:
            out.append(f"{name}: {path} lists properties but does not set additionalProperties: false")
    return out


def json_values(text):
    """Every JSON value of a text holding zero or more of them (and nothing else)."""
    dec, i, out = json.JSONDecoder(), 0, []
    while True:
        while i < len(text) and text[i].isspace():
            i += 1
        if i == len(text):
            return out
        v, i = dec.raw_decode(text, i)
        out.append(v)


def documents(root, follow_stdout):
    """(name, parsed value) of every JSON file (and *.stdout) under root, symlinks not followed."""
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if not os.path.islink(os.path.join(d, x)))
        for f in sorted(files):
            p = os.path.join(d, f)
            if os.path.islink(p):
                continue
            if f.endswith(".json") and not f.endswith(".schema.json"):
                with open(p, encoding="utf-8") as fh:
                    yield p, [json.load(fh)]
            elif follow_stdout and f.endswith(".jsonl"):
                with open(p, encoding="utf-8") as fh:
                    yield p, ("lines", [json.loads(line) for line in fh if line.strip()])
            elif follow_stdout and f.endswith(".stdout"):
                with open(p, encoding="utf-8") as fh:
                    yield p, json_values(fh.read())


def validator_for(schema, store):
    resolver = jsonschema.RefResolver.from_schema(schema, store=store)
    return jsonschema.Draft202012Validator(schema, resolver=resolver)


def stream_format(lines, by_format, store):
    """(format, "") of the JSON-lines schema every line validates against, else (None, why)."""
    best = None
    for fmt, (f, s) in sorted(by_format.items()):
        if "x-cafes-lines" not in s:
            continue
        v = validator_for(s, store)
        for n, line in enumerate(lines, 1):
            e = jsonschema.exceptions.best_match(v.iter_errors(line))
            if e is not None:
                if best is None or n > best[0]:
                    best = (n, f"line {n} against {f}: {e.message[:300]}")
                break
        else:
            return fmt, ""
    return None, best[1] if best else "the file is empty"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--outputs", help="directory of command outputs to validate as well")
    a = ap.parse_args()
    schema_dir = os.path.join(a.source, "data", "schemas")
    problems, by_format, store = [], {}, {}
    for f in sorted(os.listdir(schema_dir)):
        if not f.endswith(".schema.json"):
            continue
        with open(os.path.join(schema_dir, f), encoding="utf-8") as fh:
            s = json.load(fh)
        try:
            jsonschema.Draft202012Validator.check_schema(s)
        except jsonschema.SchemaError as e:
            problems.append(f"{f}: not a valid JSON Schema: {e.message}")
            continue
        problems += schema_rule_problems(f, s)
        fmt = s.get("x-cafes-lines", s.get("properties", {}).get("format", {}).get("const"))
        if fmt in by_format:
            problems.append(f"{f}: format {fmt} also has the schema {by_format[fmt][0]}")
        by_format[fmt] = (f, s)
        store[s.get("$id", f)] = s
    resolver_store = dict(store)

    used = {fmt: 0 for fmt in by_format}
    roots = [(os.path.join(a.source, "data"), False)]
    if a.outputs:
        roots.append((a.outputs, True))
    n_docs = 0
    for root, stdout in roots:
        for path, values in documents(root, stdout):
            rel = os.path.relpath(path, a.source if root.startswith(a.source) else root)
            if isinstance(values, tuple):
                n_docs += 1
                fmt, errors = stream_format(values[1], by_format, resolver_store)
                if fmt is None:
                    problems.append(f"{rel}: no JSON-lines schema in data/schemas/ accepts every line; " + errors)
                else:
                    used[fmt] += 1
                continue
            for k, v in enumerate(values):
                name = rel if len(values) == 1 else f"{rel} (value {k + 1})"
                n_docs += 1
                fmt = v.get("format") if isinstance(v, dict) else None
                if fmt not in by_format:
                    problems.append(f"{name}: format {fmt!r} has no schema in data/schemas/")
                    continue
                used[fmt] += 1
                f, s = by_format[fmt]
                validator = validator_for(s, resolver_store)
                for e in sorted(validator.iter_errors(v), key=lambda e: list(e.absolute_path))[:5]:
                    at = "$" + "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in e.absolute_path)
                    problems.append(f"{name}: {at}: {e.message[:300]} (schema {f})")
    for fmt, n in sorted(used.items()):
        if n == 0 and a.outputs:
            problems.append(f"{by_format[fmt][0]}: no bundled input or command output is a {fmt} document")
    print(f"{len(by_format)} schemas, {n_docs} documents: " +
          ", ".join(f"{fmt} {n}" for fmt, n in sorted(used.items())))
    if problems:
        print("\n".join(["FAILED:"] + problems), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
