#!/usr/bin/env bash
# scripts/train_stage.sh with a stand-in trainer: a stage cut short resumes with only what is left
# of its minutes, a finished stage is skipped, and the next stage gets its whole budget.
set -euo pipefail
: "${BAN_SOURCE_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The stand-in records its --max-minutes and --resume, and logs the trainer's elapsed seconds
# (FAKE_RUN seconds more than the log's last record), writing OUT.train as the real one does.
cat >"$work/ban" <<'SH'
#!/usr/bin/env bash
out= log= minutes= resume=no
while (($#)); do
  case $1 in
    --out) out=$2; shift ;; --log) log=$2; shift ;; --max-minutes) minutes=$2; shift ;; --resume) resume=yes ;;
  esac
  shift
done
last=$(tail -n 1 "$log" 2>/dev/null | sed -n 's/.*"seconds": *\([0-9.]*\).*/\1/p')
echo "{\"type\": \"end\", \"seconds\": $(( ${last%.*} + FAKE_RUN ))}" >>"$log"
echo "$minutes $resume" >>"$out.calls"
touch "$out.train"
[[ ${FAKE_KILL:-0} == 0 ]]
SH
chmod +x "$work/ban"
source "$BAN_SOURCE_DIR/scripts/train_stage.sh"
out=$work/m.pt
# Stage 1 (10 min) is killed after 240 s of training; the rerun gets the 6 minutes left.
FAKE_RUN=240 FAKE_KILL=1 train_stage "$work/ban" data "$out" 1 1e-3 10 || true
[[ ! -e "$out.stage1" ]] || { echo "a killed stage was marked done"; exit 1; }
FAKE_RUN=360 train_stage "$work/ban" data "$out" 1 1e-3 10
FAKE_RUN=999 train_stage "$work/ban" data "$out" 1 1e-3 10  # done: skipped
FAKE_RUN=300 train_stage "$work/ban" data "$out" 2 3e-4 5
expected=$'10 no\n6 yes\n5 yes'
[[ "$(cat "$out.calls")" == "$expected" ]] || { echo "calls:"; cat "$out.calls"; exit 1; }
echo "train_stage: resumed stages keep their budget"
