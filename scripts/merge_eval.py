#!/usr/bin/env python3
"""Merges `ban eval` results.json files run with the same data, protocols, seed and repeats (so
identical masks) but different methods; a later file's cells replace an earlier one's for the
same method. Writes results.json and results.csv to OUT_DIR.

    scripts/merge_eval.py OUT_DIR A/results.json B/results.json ...
"""
import json
import os
import sys


def main():
    out, paths = sys.argv[1], sys.argv[2:]
    merged, cells = None, {}
    for p in paths:
        r = json.load(open(p))
        if merged is None:
            merged = r
        elif r["protocols"] != merged["protocols"] or r["clips_per_protocol"] != merged["clips_per_protocol"]:
            sys.exit(f"merge_eval: {p} was run with other protocols or clips")
        for m in r["methods"]:
            if m not in merged["methods"]:
                merged["methods"].append(m)
        for c in r["cells"]:
            cells[(c["method"], c["protocol"], c["activity"])] = c
    merged["cells"] = list(cells.values())
    os.makedirs(out, exist_ok=True)
    json.dump(merged, open(os.path.join(out, "results.json"), "w"), indent=1)
    with open(os.path.join(out, "results.csv"), "w") as f:
        f.write("method,protocol,activity,rmse_cm,mean_position_error_cm,bone_length_error_cm,entries,seconds\n")
        for c in merged["cells"]:
            f.write(f'{c["method"]},{c["protocol"]},{c["activity"]},{c["rmse_cm"]},{c["mean_position_error_cm"]},'
                    f'{c["bone_length_error_cm"]},{c["entries"]},{c["seconds"]}\n')


if __name__ == "__main__":
    main()
