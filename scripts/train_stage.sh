# Sourced by the training scripts: one resumable stage of `ban train`.
#
#   train_stage BAN DATA OUT N LR MINUTES ARGS...
#
# Trains OUT on DATA at learning rate LR for MINUTES of training time in all (resuming OUT.train
# when it exists), then leaves OUT.stageN; a stage whose marker exists is skipped, so a rerun
# continues where it stopped. A stage cut short (a session's end) gets only what is left of its
# MINUTES when it resumes: OUT.stageN.start holds the trainer's elapsed seconds (the "seconds" of
# the last record of OUT.log.jsonl) when the stage began. Before this file existed, a resumed stage
# started its budget afresh (the Bandai Namco LSTM's first stage ran 104 min, docs/model-card.md).
train_stage() {
  local ban=$1 data=$2 out=$3 n=$4 lr=$5 minutes=$6
  shift 6
  [[ -e "$out.stage$n" ]] && return 0
  local resume=() left=$minutes now=0
  if [[ -e "$out.train" ]]; then
    resume=(--resume)
    now=$(train_stage_seconds "$out.log.jsonl")
  fi
  if [[ -e "$out.stage$n.start" ]]; then
    left=$(python3 -c "import sys; print('%g' % max(0.0, $minutes - ($now - float(sys.argv[1])) / 60))" "$(cat "$out.stage$n.start")")
  else
    echo "$now" >"$out.stage$n.start"
  fi
  if python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) > 0.05 else 1)" "$left"; then
    "$ban" train --data "$data" --out "$out" --log "$out.log.jsonl" --lr "$lr" --max-minutes "$left" "${resume[@]}" "$@" || return
  fi
  touch "$out.stage$n"
}

# The trainer's elapsed seconds in the last record of a JSONL log that has them (0 without one).
train_stage_seconds() {
  python3 - "$1" <<'PY'
import json, sys
seconds = 0.0
try:
    for line in open(sys.argv[1]):
        try:
            seconds = float(json.loads(line).get("seconds", seconds))
        except (ValueError, AttributeError):
            pass
except OSError:
    pass
print(seconds)
PY
}
