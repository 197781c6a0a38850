#!/usr/bin/env python3
"""Checks a `digfleet detect-eval` JSON against recall targets by distance band.

Usage: check_recall.py RESULT.json MIN:MAX:RECALL [MIN:MAX:RECALL ...]
Each target names a band of the JSON's recall_by_distance (its min and max, metres) and the least
recall at IoU 0.5 it must reach. Prints every band's figure; exits 1 if a target is missed or its
band is absent, 2 on a file that cannot be read.
"""
import json
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path = argv[1]
    try:
        with open(path) as f:
            bands = json.load(f)["recall_by_distance"]
    except (OSError, ValueError, KeyError) as e:
        print(f"{path}: cannot read recall_by_distance ({e})", file=sys.stderr)
        return 2
    missed = 0
    for target in argv[2:]:
        try:
            low, high, least = (float(x) for x in target.split(":"))
        except ValueError:
            print(f"{target}: a target is MIN:MAX:RECALL", file=sys.stderr)
            return 2
        band = next((b for b in bands if b["min"] == low and b["max"] == high), None)
        if band is None:
            print(f"{path}: no band {low:g}-{high:g} m")
            missed += 1
            continue
        found = round(band["recall"] * band["boxes"])
        verdict = "met" if band["recall"] >= least else "MISSED"
        print(f"{low:g}-{high:g} m: {100 * band['recall']:.2f} % ({found} of {band['boxes']} boxes), "
              f"target {100 * least:g} %: {verdict}")
        missed += band["recall"] < least
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
