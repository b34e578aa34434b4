# Sourced by the training scripts: one resumable stage of `ban train`.
#
#   train_stage BAN DATA OUT N LR MINUTES ARGS...
#
# Trains OUT on DATA at learning rate LR for MINUTES (resuming OUT.train when it exists), then
# leaves OUT.stageN; a stage whose marker exists is skipped, so a rerun continues where it stopped.
train_stage() {
  local ban=$1 data=$2 out=$3 n=$4 lr=$5 minutes=$6
  shift 6
  [[ -e "$out.stage$n" ]] && return 0
  local resume=()
  [[ -e "$out.train" ]] && resume=(--resume)
  "$ban" train --data "$data" --out "$out" --log "$out.log.jsonl" --lr "$lr" --max-minutes "$minutes" "${resume[@]}" "$@"
  touch "$out.stage$n"
}
