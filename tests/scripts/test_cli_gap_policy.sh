#!/usr/bin/env bash
# `ban recover` gap policy and report on a real clip: --max-gap leaves the long gap missing and
# lists it, --report (JSON and CSV) has one row per gap with what filled it, --mask-out marks
# exactly the filled samples, --only/--exclude keep other joints' gaps open, and a bad report path
# is refused before anything is written.
set -euo pipefail
: "${BAN_CLI:?}" "${BAN_DATA_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ban=$BAN_CLI
"$ban" convert "$BAN_DATA_DIR/cmu/running/02_03.amc" --asf "$BAN_DATA_DIR/cmu/asf/02.asf" -o "$work/truth.csv" >/dev/null
"$ban" corrupt "$work/truth.csv" --protocol long-gap:1.0:lwrist --seed 4 -o "$work/a.csv" >/dev/null
"$ban" corrupt "$work/a.csv" --protocol long-gap:0.25:rtibia --seed 9 -o "$work/damaged.csv" >/dev/null

out=$("$ban" recover "$work/damaged.csv" --method spline --max-gap 0.5 --report "$work/r.json" --mask-out "$work/m.csv" -o "$work/f.csv")
echo "$out"
grep -q "left open: 1 gap" <<<"$out"
grep -q "  lwrist frames" <<<"$out"
python3 - "$work" <<'PY'
import csv, json, sys
w = sys.argv[1]
def rows(p):
    return list(csv.reader(l for l in open(p) if not l.startswith("#")))
dam, fil, mask = rows(f"{w}/damaged.csv"), rows(f"{w}/f.csv"), rows(f"{w}/m.csv")
head = dam[0]
col = {n: i for i, n in enumerate(head)}
names = mask[0][1:]
filled = left = 0
for d, f, m in zip(dam[1:], fil[1:], mask[1:]):
    for j, name in enumerate(names):
        c = col[name + "_x"]
        missing, now = d[c] == "", f[c] != ""
        assert int(m[j + 1]) == (missing and now), (name, d[0])
        if missing and not now: left += 1; assert name == "lwrist", name
        filled += missing and now
assert left == 120 and filled == 30, (left, filled)   # 1 s and 0.25 s at 120 fps
rep = json.load(open(f"{w}/r.json"))
gaps = {g["joint"]: g for g in rep["gaps"]}
assert set(gaps) == {"lwrist", "rtibia"}, gaps
assert gaps["lwrist"]["filled"] is False and gaps["lwrist"]["frames"] == 120 and gaps["lwrist"]["method"] == ""
assert gaps["rtibia"]["filled"] is True and gaps["rtibia"]["method"] == "spline" and gaps["rtibia"]["seconds"] == 0.25
print("max-gap, report and mask agree:", filled, "filled,", left, "left open")
PY

# The ensemble's report carries each gap's weights and expected error; CSV form.
"$ban" recover "$work/damaged.csv" --report "$work/r.csv" -o "$work/e.csv" >/dev/null
python3 - "$work" <<'PY'
import csv, sys
r = list(csv.DictReader(open(f"{sys.argv[1]}/r.csv")))
assert len(r) == 2 and all(x["method"] == "ensemble" and float(x["expected_rmse"]) > 0 and "ban" in x["weights"] for x in r), r
PY

# --only: the other joint's gap stays missing; --exclude the same the other way round.
"$ban" recover "$work/damaged.csv" --method linear --only rtibia --report "$work/o.json" -o "$work/o.csv" >/dev/null
python3 -c "import json,sys; g={x['joint']:x['filled'] for x in json.load(open(sys.argv[1]))['gaps']}; assert g=={'lwrist':False,'rtibia':True}, g" "$work/o.json"
"$ban" recover "$work/damaged.csv" --method linear --exclude rtibia --report "$work/x.json" -o "$work/x.csv" >/dev/null
python3 -c "import json,sys; g={x['joint']:x['filled'] for x in json.load(open(sys.argv[1]))['gaps']}; assert g=={'lwrist':True,'rtibia':False}, g" "$work/x.json"

# A joint the clip never observes: a classical fill leaves it missing and says why; --fill-unseen
# fills it anyway; the ensemble's network knows the joint and fills it (the CMU-31 model, within
# a few cm of the truth).
python3 - "$work" <<'PY'
import sys
w = sys.argv[1]
lines = open(f"{w}/truth.csv").read().splitlines()
out, idx = [], None
for l in lines:
    if l.startswith("#"): out.append(l); continue
    c = l.split(",")
    if idx is None:
        idx = {i for i, x in enumerate(c) if x.startswith("lfoot_")}; out.append(l); continue
    out.append(",".join("" if i in idx else v for i, v in enumerate(c)))
open(f"{w}/unseen.csv", "w").write("\n".join(out) + "\n")
PY
"$ban" info "$work/unseen.csv" | grep -q "^unseen:    1 never observed (lfoot); "
out=$("$ban" recover "$work/unseen.csv" --method spline --report "$work/u.json" -o "$work/u.csv")
grep -q "left open: 1 gap" <<<"$out"
grep -q "lfoot frames 0-.*: never observed in the clip, and no model that knows it filled it" <<<"$out"
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
g = json.load(open(f"{w}/u.json"))["gaps"]
assert len(g) == 1 and g[0]["joint"] == "lfoot" and g[0]["filled"] is False, g
assert g[0]["why_open"] == "never observed in the clip, and no model that knows it filled it", g
rows = [l.split(",") for l in open(f"{w}/u.csv") if not l.startswith("#")]
c = rows[0].index("lfoot_x")
assert all(r[c] == "" for r in rows[1:]), "the unseen joint was written"
PY
"$ban" recover "$work/unseen.csv" --method spline --fill-unseen -o "$work/uf.csv" | grep -q "filled 173 of"
"$ban" recover "$work/unseen.csv" --report "$work/ue.json" -o "$work/ue.csv" >/dev/null
python3 -c "import json,sys; g=json.load(open(sys.argv[1]))['gaps']; assert g[0]['filled'] and 'why_open' not in g[0], g" "$work/ue.json"
"$ban" score "$work/truth.csv" "$work/ue.csv" --mask "$work/unseen.csv" --json | python3 -c "
import json, sys
s = json.load(sys.stdin)
print('never-observed lfoot by the ensemble:', s)
assert s['rmse'] < 1.0, s   # ASF units (5.6 cm): the network's estimate, not the hip-level mean (~8 units)
"

# Refused before anything is written.
if "$ban" recover "$work/damaged.csv" --method linear --report "$work/r.txt" -o "$work/bad.csv" 2>"$work/err"; then exit 1; fi
grep -q "a gap report is .json or .csv" "$work/err"
[[ ! -e "$work/bad.csv" ]]
if "$ban" recover "$work/damaged.csv" --method linear --only nosuchjoint -o "$work/bad.csv" 2>"$work/err"; then exit 1; fi
grep -q "nosuchjoint" "$work/err"
[[ ! -e "$work/bad.csv" ]]
echo "gap policy ok"
