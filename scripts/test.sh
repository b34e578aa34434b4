#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs dependencies, builds, runs ctest,
# then runs each libFuzzer harness for BAN_FUZZ_SECONDS (default 30; 0 skips; clang comes from
# Debian packages). A fuzzer crash fails the suite (its input lands in build/fuzz/artifacts/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
fuzz_seconds=${BAN_FUZZ_SECONDS:-30}
if [[ "$fuzz_seconds" != 0 ]]; then export BAN_SETUP_FUZZ=1; fi
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
build=${BAN_BUILD_DIR:-$root/build}
cd "$build"
ctest --output-on-failure -j "${BAN_TEST_JOBS:-2}" --timeout 1500
if [[ "$fuzz_seconds" != 0 ]]; then
  BAN_FUZZ_DIR="$build/fuzz" "$root/scripts/fuzz.sh" "$fuzz_seconds"
fi
