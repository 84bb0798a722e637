#!/usr/bin/env bash
# Installs Vantage from a build folder into a temporary prefix and runs the examples against
# that installed package only (not the build tree), as an outside project would: the C++
# consumer through find_package(Vantage), the C consumer through pkg-config, the Python
# consumer through ctypes, and vantage-run's pose stream into the UDP receiver. The site is
# projects/demo's, calibrated and given landmarks by the installed vantage-site on a short
# recording the installed vantage-sim makes. CI runs it (.ci/run).
#
#   examples/run_examples.sh [BUILD_DIR]       (default: build)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(realpath "${1:-$root/build}")
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage-examples.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
step() { echo "run_examples: $*"; }

step "installing $build into $prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
bin="$prefix/bin"
data=$(sed -n 's/^VANTAGE_DATA_DIR:PATH=//p' "$build/CMakeCache.txt")
export OPENCV_IO_ENABLE_OPENEXR=1

step "a 4 s recording at the demo spot (PNG and AVI frames), the demo site calibrated on it"
sim=("$bin/vantage-sim" --panorama "$data/city.exr" --seconds 4 --seed 3
     --initial-azimuth-deg -70 --drift-deg-per-hour 200 --quiet)
"${sim[@]}" --out "$work/rec-png"
"${sim[@]}" --frames avi --out "$work/rec-avi"
cp "$root/projects/demo/site.json" "$work/site.json"
"$bin/vantage-site" calibrate "$work/site.json" --recording "$work/rec-png" --at-frame 30 \
  --initial-azimuth-deg -70 >/dev/null
"$bin/vantage-site" auto-landmarks "$work/site.json" --recording "$work/rec-png" --count 8 \
  --from-frame 30 --seconds 2 >/dev/null 2>&1

step "the C++ and C examples, configured with find_package(Vantage) from the prefix"
cmake -S "$root/examples" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/replay_recording" "$work/site.json" "$work/rec-avi"

step "the Python example, the C interface through ctypes"
lib=$(ls "$prefix"/lib/libvantage_runtime.so.* | head -1)
python3 "$root/examples/python_orientation.py" --lib "$lib" --write-gray "$work/frames.gray" \
  "$work/site.json" "$work/rec-png"

step "the C example again, built with pkg-config alone"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
# shellcheck disable=SC2046
cc -std=c11 -Wall -Werror "$root/examples/c_orientation.c" -o "$work/c_orientation" \
  $(pkg-config --cflags --libs vantage-runtime) -lm -Wl,-rpath,"$prefix/lib"
"$work/c_orientation" "$work/site.json" "$work/rec-png" "$work/frames.gray"

step "vantage-run on the recording's video and sensor log, poses into the UDP receiver"
port=$((20000 + RANDOM % 20000))
python3 "$root/examples/pose_receiver.py" --port $((port + 1)) --seconds 7 --every 250 \
  > "$work/poses.txt" &
receiver=$!
"$bin/vantage-run" --site "$work/site.json" --camera "$work/rec-avi/frames.avi" \
  --sensor "udp://127.0.0.1:$port" --pose-out "udp://127.0.0.1:$((port + 1))" \
  --duration-s 6 --quiet 2> "$work/run.txt" &
run=$!
sleep 0.5
"$bin/vantage-sensor-send" "$work/rec-avi" --port "$port" --quiet
wait "$run" || { cat "$work/run.txt"; exit 1; }
wait "$receiver" || { cat "$work/poses.txt" "$work/run.txt"; exit 1; }
cat "$work/poses.txt"
poses=$(sed -n 's/^\([0-9]*\) poses received.*/\1/p' "$work/poses.txt")
if [ "${poses:-0}" -lt 900 ]; then
  echo "run_examples: only ${poses:-0} poses received (expected about 1000)" >&2
  cat "$work/run.txt" >&2
  exit 1
fi
step "all examples ran"
