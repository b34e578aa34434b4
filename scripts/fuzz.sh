#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/) and runs each for SECONDS_PER_TARGET (default 60), one
# at a time, single process; prints the executions per target. Seed corpora are made at run
# time from the real data (${BAN_DATA_DIR:-../shared/data}, never copied into the project) and
# tests/data. Crashes land in ${BAN_FUZZ_DIR:-build-fuzz}/artifacts/<target>/; keep each one as a
# regression file under tests/data/fuzz-regressions/<reader>/ (tests/test_fuzz_regressions.cpp).
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]    targets: asf amc bvh csv c3d trc checkpoint_file
# Needs clang + libFuzzer (BAN_SETUP_FUZZ=1 scripts/setup.sh).
# BAN_FUZZ_RUNS=N stops a target after N executions (the time stays the upper bound).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(asf amc bvh csv c3d trc checkpoint_file)
fi
build=${BAN_FUZZ_DIR:-$root/build-fuzz}
data=${BAN_DATA_DIR:-$root/../shared/data}
jobs=${BAN_JOBS:-1}

CC=clang CXX=clang++ cmake -S "$root/fuzz" -B "$build" >/dev/null
cmake --build "$build" -j "$jobs" --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null

# ---- seed corpora (rebuilt every run; the fuzzer's own finds accumulate in corpus/<target>) ----
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{asf,amc,bvh,csv,c3d,trc,checkpoint_file}
cp "$root"/tests/data/io/*.asf "$root"/tests/data/malformed/*.asf "$seeds/asf/" 2>/dev/null || true
cp "$root"/tests/data/io/*.amc "$root"/tests/data/malformed/*.amc "$seeds/amc/" 2>/dev/null || true
cp "$root"/tests/data/io/*.bvh "$root"/tests/data/malformed/*.bvh "$seeds/bvh/" 2>/dev/null || true
cp "$root"/tests/data/io/*.csv "$root"/tests/data/malformed/*.csv "$seeds/csv/" 2>/dev/null || true
cp "$root"/tests/data/io/*.c3d "$root"/tests/data/malformed/*.c3d "$seeds/c3d/" 2>/dev/null || true
cp "$root"/tests/data/io/*.trc "$root"/tests/data/malformed/*.trc "$seeds/trc/" 2>/dev/null || true
for d in asf amc bvh csv c3d trc checkpoint_file; do
  cp "$root"/tests/data/fuzz-regressions/$d/* "$seeds/$d/" 2>/dev/null || true
done
if [[ -d "$data" ]]; then
  # Real TRC files: the header and the first 3 rows (NumFrames fixed to match).
  while IFS= read -r f; do
    awk -F'\t' 'BEGIN{OFS="\t"} NR==3{$3="3"; if (NF>=8) $8="3"} NR<=5{print; next}
         /^[ \t\r]*$/{print; next} {if (n++ < 3) print}' "$f" >"$seeds/trc/real_$(basename "$f")"
  done < <(find "$data" -name '*.trc' | sort | head -6)
  find "$data" -name '*.asf' -exec cp {} "$seeds/asf/" \; 2>/dev/null || true
  # Real BVH files: the hierarchy plus the first 3 frames ("Frames:" fixed to match).
  while IFS= read -r f; do
    awk 'BEGIN{m=0} /^MOTION/{m=1; print; next}
         m==1 && /^Frames:/{print "Frames: 3"; next}
         m==1 && /^Frame Time:/{print; m=2; n=0; next}
         m==2{if (n++ < 3) print; next} {print}' "$f" >"$seeds/bvh/real_$(basename "$f")"
  done < <(find "$data" -name '*.bvh' | sort | head -8)
  # Real AMC files (for CMU skeletons, so most bone names are unknown to the fixed ASF): the
  # header and the first 2 frames, for their formatting.
  while IFS= read -r f; do
    awk '/^[0-9]+[ \t\r]*$/{n++} n<=2{print}' "$f" >"$seeds/amc/real_$(basename "$f")"
  done < <(find "$data" -name '*.amc' | sort | head -4)
fi
# A valid CSV (none in the data) in each dialect the reader knows.
printf '# fps=120\n# units=cm\nframe,root_x,root_y,root_z,a_x,a_y,a_z\n0,1.5,90.25,3,,,\n1,1.5,90.5,3.25,10.5,80,2\n' >"$seeds/csv/valid.csv"
printf '# units=file\r\n# file_unit_metres=0.056444\r\nframe,c_d_z,c_d_y,c_d_x,b_x,b_y,b_z\r\n5,1,2,3,nan,NaN,\r\n6,-0,1e-300,4,1,2,3\r\n' >"$seeds/csv/valid_crlf.csv"
BAN_FUZZ_WRITE_SEEDS="$seeds/checkpoint_file" "$build/fuzz_checkpoint_file" >/dev/null 2>&1 || true

declare -A max_len=([asf]=16384 [amc]=8192 [bvh]=16384 [csv]=8192 [c3d]=8192 [trc]=16384 [checkpoint_file]=4096)
summary=()
status=0
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  dict=()
  [[ -f "$root/fuzz/$t.dict" ]] && dict=(-dict="$root/fuzz/$t.dict")
  log=$build/fuzz_$t.log
  echo "fuzz: $t for ${seconds}s (log: $log)"
  rc=0
  runs=()
  [[ -n "${BAN_FUZZ_RUNS:-}" ]] && runs=(-runs="$BAN_FUZZ_RUNS")
  "$build/fuzz_$t" "$corpus" "$seeds/$t" "${dict[@]}" "${runs[@]}" -max_total_time="$seconds" -max_len="${max_len[$t]}" \
    -timeout=10 -rss_limit_mb=2560 -malloc_limit_mb=2560 -print_final_stats=1 -artifact_prefix="$artifacts/" \
    >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  if ((rc != 0)); then
    status=1
    summary+=("$t: FAILED (rc $rc) after ${execs:-?} executions; see $log and $artifacts/")
  else
    summary+=("$t: ${execs:-?} executions (${rate:-?}/s, ${cov:-cov ?}), no crash")
  fi
done
printf '%s\n' "${summary[@]}"
exit $status
