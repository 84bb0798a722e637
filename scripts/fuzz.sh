#!/usr/bin/env bash
# Builds the readers' fuzzers (clang, libFuzzer + ASan + UBSan) in the sanitizer build folder
# (build-asan unless --build-dir names another; configured here when it is not there yet) and
# runs each on a copy of its seed corpus, SECONDS split between them: the site loader,
# the bounded JSON parser, the project reader, the glTF loader and the recording reader.
# Fails on a crash, a leak, undefined behaviour, an input slower than 10 s or a build error;
# the offending input is kept in <build-dir>/fuzz-artifacts/<fuzzer>/ (crash-*, leak-*,
# timeout-*), to replay with
#   <build-dir>/tests/fuzz/fuzz_<name> <file>
#
#   scripts/fuzz.sh [SECONDS] [--build-dir DIR] [-- LIBFUZZER_ARGS...]     (60 s by default)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=60
build_dir="$root/build-asan"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$(realpath -m "$2"); shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *[!0-9]*|'') echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    *) seconds=$1; shift ;;
  esac
done

for tool in clang++ cmake ninja; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool is not installed" >&2; exit 2; }
done

# The sanitizer build of scripts/setup.sh --sanitize (which turns the fuzzers on).
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DVANTAGE_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug -DVANTAGE_BUILD_FUZZERS=ON \
    -DVANTAGE_BUILD_GUI=OFF -DVANTAGE_BUILD_BENCH=OFF >/dev/null
elif ! grep -q '^VANTAGE_BUILD_FUZZERS:BOOL=ON' "$build_dir/CMakeCache.txt"; then
  cmake -S "$root" -B "$build_dir" -DVANTAGE_BUILD_FUZZERS=ON >/dev/null
fi
fuzzers=(site_loader json_reader project_reader gltf_loader recording_reader)
cmake --build "$build_dir" --target "${fuzzers[@]/#/fuzz_}"

# Seeds: the corpus folders, plus the project's own demo files where they fit.
seed() {
  case "$1" in
    site_loader) cp "$root"/tests/fuzz/corpus/site/* "$2/" ;;
    json_reader) cp "$root"/tests/fuzz/corpus/site/* "$root"/projects/demo/project.json "$2/" ;;
    project_reader) cp "$root"/tests/fuzz/corpus/project/* "$root"/projects/demo/project.json "$2/" ;;
    gltf_loader) cp "$root"/tests/fuzz/corpus/gltf/* "$root"/models/portland-rooftop.gltf "$2/" ;;
    recording_reader) cp "$root"/tests/fuzz/corpus/recording/* "$2/" ;;
  esac
}

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
each=$(( seconds / ${#fuzzers[@]} ))
[ "$each" -ge 5 ] || each=5
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
for name in "${fuzzers[@]}"; do
  corpus="$work/$name"
  mkdir -p "$corpus" "$build_dir/fuzz-artifacts/$name"
  seed "$name" "$corpus"
  dict=()
  [ "$name" = site_loader ] && dict=(-dict="$root/tests/fuzz/site.dict")
  echo "fuzz.sh: fuzzing $name for $each s (corpus of $(ls "$corpus" | wc -l) files)"
  # libFuzzer exits non-zero on any finding; detect_leaks is on under ASan by default.
  log="$work/$name.log"
  status=0
  "$build_dir/tests/fuzz/fuzz_$name" \
    -max_total_time="$each" -timeout=10 -rss_limit_mb=2048 -max_len=65536 "${dict[@]}" \
    -artifact_prefix="$build_dir/fuzz-artifacts/$name/" -print_final_stats=1 "${extra[@]}" \
    "$corpus" >"$log" 2>&1 || status=$?
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)" "$log" | sed "s/^/fuzz.sh: $name /" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log" >&2
    echo "fuzz.sh: $name failed (exit $status); the input is in $build_dir/fuzz-artifacts/$name/" >&2
    exit 1
  fi
done
echo "fuzz.sh: no crash, leak or undefined behaviour in $each s for each of ${#fuzzers[@]} readers"
