#!/usr/bin/env bash
# The whole test suite, as CI runs it: install what is missing, check formatting, build with
# -Werror and run every test; then the same suite built with AddressSanitizer and
# UndefinedBehaviorSanitizer. Exits non-zero on the first failure. Tests whose suite name holds
# "Slow" (real-data training runs, over 10 s in Release) run in the release pass only.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh

echo "== clang-format check" >&2
mapfile -t files < <(git ls-files '*.hpp' '*.cpp' '*.h' 2>/dev/null || find include src tests benchmarks examples -name '*.[ch]pp')
if ((${#files[@]})); then
  clang-format --dry-run --Werror "${files[@]}"
fi

echo "== release build and tests" >&2
SCENELAB_BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)" --timeout 900)

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build and tests" >&2
# -O1 -g1 (line tables only) rather than RelWithDebInfo's -O2 -g: the sanitizer build is most of
# CI's build time, and this halves it (one test file: 77 s -> 41 s); reports keep file:line.
SCENELAB_BUILD_DIR=build-asan bash scripts/build.sh -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  -DSCENELAB_SANITIZE=address,undefined -DSCENELAB_BUILD_BENCHMARKS=OFF
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build-asan && ctest --output-on-failure -j "$(nproc)" --timeout 1800 -LE package -E Slow)
