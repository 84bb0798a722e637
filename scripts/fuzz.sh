#!/usr/bin/env bash
# Builds the site-file fuzzer (clang, libFuzzer + ASan + UBSan) in its own build folder and
# runs it on a copy of the seed corpus. Fails on a crash, a leak, undefined behaviour, an
# input slower than 10 s or a build error; the offending input is kept in
# <build-dir>/fuzz-artifacts/ (crash-*, leak-*, timeout-*), to replay with
#   <build-dir>/tests/fuzz/fuzz_site_loader <file>
#
#   scripts/fuzz.sh [SECONDS] [--build-dir DIR] [-- LIBFUZZER_ARGS...]     (60 s by default)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=60
build_dir="$root/build-fuzz"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$(realpath -m "$2"); shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *[!0-9]*|'') echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    *) seconds=$1; shift ;;
  esac
done

for tool in clang++ cmake ninja; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool is not installed" >&2; exit 2; }
done

if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build_dir" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVANTAGE_BUILD_FUZZERS=ON -DVANTAGE_BUILD_GUI=OFF \
    -DVANTAGE_BUILD_BENCH=OFF -DBUILD_TESTING=OFF >/dev/null
fi
cmake --build "$build_dir" --target fuzz_site_loader

corpus=$(mktemp -d "${TMPDIR:-/tmp}/vantage-fuzz-corpus.XXXXXX")
trap 'rm -rf "$corpus"' EXIT
cp "$root"/tests/fuzz/corpus/site/* "$corpus/"
mkdir -p "$build_dir/fuzz-artifacts"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
echo "fuzz.sh: fuzzing parseSite for $seconds s (corpus of $(ls "$corpus" | wc -l) files)"
# libFuzzer exits non-zero on any finding; detect_leaks is on under ASan by default.
"$build_dir/tests/fuzz/fuzz_site_loader" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -dict="$root/tests/fuzz/site.dict" -artifact_prefix="$build_dir/fuzz-artifacts/" \
  -print_final_stats=1 "${extra[@]}" "$corpus"
echo "fuzz.sh: no crash, leak or undefined behaviour in $seconds s"
