#!/usr/bin/env bash
# Drives Trace mode of `vantage` in a window (run under xvfb-run by ctest): on a copy of the
# demo with a 90 deg camera (the hold's view holds a whole gable of the demo's buildings),
# take the head by hand (H), enter Trace mode (T), click a polyline of 4 vertices 1.5 px off
# a chain of the demo model's edges, end it (Enter), a second one of 2 vertices on the sky
# (not snapped), screenshot (F12), save the model (W),
# save the project (Ctrl+S), quit. Then the project must list the traced model, and its
# vertices, snapped to the frame's edges, must lie on the demo model's.
#   vantage_trace_test.sh VANTAGE_EXE CHECK_EXE
# VANTAGE_KEEP_SHOTS=DIR keeps the screenshot as DIR/vantage-trace.png.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/first_frame.sh"
vantage=$1
check=$2
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export XDG_STATE_HOME="$work/state"

"$check" prepare "$work" 90
"$check" tracechain "$work" 3 >"$work/chain.txt"
"$vantage" "$work/project.json" --ready-file "$work/ready" --shot-prefix "$work/shot" \
  >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame
read -r _ image_x image_y scale <"$work/ready"
xdotool mousemove --window "$win" 1100 790
sleep 0.5

actions=0
tap() { xdotool key "$1"; sleep 0.4; actions=$((actions + 1)); }
tap h       # the head by hand: Trace mode takes its orientation
tap t       # Trace mode
while read -r px py; do
  sx=$(awk -v x="$image_x" -v p="$px" -v s="$scale" 'BEGIN { printf "%d", x + (p + 0.5) * s + 0.5 }')
  sy=$(awk -v y="$image_y" -v p="$py" -v s="$scale" 'BEGIN { printf "%d", y + (p + 0.5) * s + 0.5 }')
  xdotool mousemove --window "$win" "$sx" "$sy"
  sleep 0.3
  xdotool click 1
  sleep 0.5  # longer than a double click
  actions=$((actions + 1))
done <"$work/chain.txt"
tap Return  # the polyline is done
# A second polyline across the sky: nothing to snap to, drawn red with the reason, saved as
# clicked.
for p in "380 60" "440 70"; do
  set -- $p
  sx=$(awk -v x="$image_x" -v p="$1" -v s="$scale" 'BEGIN { printf "%d", x + (p + 0.5) * s }')
  sy=$(awk -v y="$image_y" -v p="$2" -v s="$scale" 'BEGIN { printf "%d", y + (p + 0.5) * s }')
  xdotool mousemove --window "$win" "$sx" "$sy"
  sleep 0.3
  xdotool click 1
  sleep 0.5
  actions=$((actions + 1))
done
tap Return
xdotool mousemove --window "$win" 1100 790  # the loupe off the image for the screenshot
sleep 1.0   # the snap runs on the shown frame
xdotool key F12
sleep 0.5
tap w       # the traced model into the spot's folder, added to its models
sleep 0.5
tap ctrl+s
tap ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=
cat "$work/vantage.log"
echo "trace: $actions operator actions"
[ -f "$work/shot-1.png" ] || { echo "no screenshot"; exit 1; }
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-trace.png"; fi
"$check" screenshot "$work/shot-1.png"
"$check" traced "$work" traced 3
