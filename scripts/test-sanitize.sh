#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMake option
# BAN_SANITIZE=ON, gcc, RelWithDebInfo) in ${BAN_SANITIZE_DIR:-build-asan}. Not in CI (too slow
# for its budget): run it before a release and after touching parsers or memory handling.
#   scripts/test-sanitize.sh [ctest -R regex]
# BAN_JOBS (default 1) sets the build parallelism, BAN_TEST_JOBS (default 1) ctest's.
# Sanitizer settings and why: docs/dev/fuzzing.md ("Sanitizers").
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BAN_SANITIZE_DIR:-$root/build-asan}
start=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBAN_SANITIZE=ON >/dev/null
cmake --build "$build" -j "${BAN_JOBS:-1}"
built=$(date +%s)

# LibTorch (Debian, built without sanitizers) keeps static registries alive until exit, which
# LeakSanitizer would report as leaks: suppressed by library (scripts/sanitize/lsan.supp).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/scripts/sanitize/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$root/scripts/sanitize/ubsan.supp}
cd "$build"
rc=0
# test_install_consumer and test_plugin build uninstrumented programs against the installed
# (instrumented) libban_core.so and libban_torch.so; such a program segfaults at start-up unless libasan is preloaded,
# which would also preload it into cmake and the compiler those tests run. They test packaging,
# not memory safety, and run in the normal suite: skipped here.
ctest --output-on-failure -j "${BAN_TEST_JOBS:-1}" --timeout 3600 -E '^(test_install_consumer|test_plugin)$' \
  ${1:+-R "$1"} || rc=$?
end=$(date +%s)
echo "test-sanitize: build $((built - start)) s, tests $((end - built)) s (rc $rc)"
exit $rc
