#!/usr/bin/env python3
"""Validates every config shipped in data/ against its JSON Schema in schemas/, and checks that each bad
config in tests/bad_configs/<kind>/ (a JSON merge patch on that kind's shipped default) is rejected by the
schema, as the C++ loader rejects it (tests/test_configs.cpp). Run with Debian's /usr/bin/python3."""
import glob
import json
import os
import sys

import jsonschema

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Which schema each shipped config follows: robot parameter files by folder, configs by the prefix of
# their name (data/configs/<kind>[-variant].json); in data/studies/, study files, recipes' configs and pool
# files (pool-*.json, scripts/pool_grids.py).
DEFAULTS = {"robot": "data/robots/touch.json", "sim": "data/configs/sim.json", "record": "data/configs/record.json",
            "prepare": "data/configs/prepare.json", "train": "data/configs/train.json",
            "run": "data/configs/run.json", "evaluate": "data/configs/evaluate.json"}


def schema_for(path):
    rel = os.path.relpath(path, ROOT)
    if rel.startswith("data/robots/"):
        return "robot"
    if rel.startswith("data/configs/"):
        return os.path.basename(rel).split(".")[0].split("-")[0]
    if rel.startswith("data/studies/"):  # study files, and the configs of their recipes by prefix
        kind = os.path.basename(rel).split(".")[0].split("-")[0]
        return kind if kind in DEFAULTS or kind == "pool" else "study"
    return None


def load(path):
    with open(path) as f:
        return json.load(f)


def merge_patch(target, patch):
    """RFC 7386."""
    if not isinstance(patch, dict):
        return patch
    result = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            result.pop(key, None)
        else:
            result[key] = merge_patch(result.get(key), value)
    return result


def validator(kind):
    # Schemas refer to each other by file name ($ref "sim.schema.json"), resolved against their $id.
    store = {}
    for path in glob.glob(os.path.join(ROOT, "schemas", "*.schema.json")):
        s = load(path)
        jsonschema.Draft7Validator.check_schema(s)
        store[s["$id"]] = s
    schema = load(os.path.join(ROOT, "schemas", kind + ".schema.json"))
    resolver = jsonschema.RefResolver.from_schema(schema, store=store)
    return jsonschema.Draft7Validator(schema, resolver=resolver)


def main():
    failures = []
    shipped = sorted(glob.glob(os.path.join(ROOT, "data", "**", "*.json"), recursive=True))
    checked = 0
    for path in shipped:
        kind = schema_for(path)
        if kind is None:
            continue
        if not os.path.exists(os.path.join(ROOT, "schemas", kind + ".schema.json")):
            failures.append(f"{path}: no schema schemas/{kind}.schema.json")
            continue
        errors = list(validator(kind).iter_errors(load(path)))
        for e in errors:
            failures.append(f"{path}: /{'/'.join(map(str, e.path))}: {e.message}")
        checked += 1
    bad = sorted(glob.glob(os.path.join(ROOT, "tests", "bad_configs", "*", "*.json")))
    for path in bad:
        kind = os.path.basename(os.path.dirname(path))
        doc = merge_patch(load(os.path.join(ROOT, DEFAULTS[kind])), load(path))
        if validator(kind).is_valid(doc):
            failures.append(f"{path}: the schema accepts a config the loader must reject")
    print(f"validated {checked} shipped configs and {len(bad)} bad configs")
    for f in failures:
        print("FAIL", f)
    if checked == 0 or not bad:
        print("FAIL nothing was checked")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
