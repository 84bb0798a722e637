#!/usr/bin/env bash
# Drives `vantage` in a window (run under xvfb-run by ctest): a screenshot (F12) of the
# camera image in colour, the colour image off (C) and another screenshot, on again; capture
# R_ST^0 with Space during the calibration hold, nudge theta_SV by +0.5 deg with the Right
# arrow, save with Ctrl+S, quit with Ctrl+Q; then checks the two screenshots (colour, then
# none), the saved site against the simulator's truth and a screenshot of the calibrated demo.
#   vantage_window_test.sh VANTAGE_EXE CHECK_EXE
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

"$check" prepare "$work"
"$vantage" "$work/project.json" --ready-file "$work/ready" --shot-prefix "$work/shot" \
  >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame

sleep 0.5
xdotool key F12                     # colour (View > Colour image is on by default)
sleep 0.5
xdotool key --delay 150 c           # the grey image the matcher sees
sleep 0.5
xdotool key F12
sleep 0.5
xdotool key --delay 150 c

sleep 0.5
xdotool key --delay 150 space       # capture during the 60 s hold
sleep 0.5
for _ in 1 2 3 4 5; do xdotool key --delay 150 Right; done  # theta_SV + 0.5 deg
sleep 0.3
xdotool key --delay 150 ctrl+s
sleep 0.5
xdotool key --delay 150 ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=

[ -f "$work/shot-1.png" ] && [ -f "$work/shot-2.png" ] || { cat "$work/vantage.log"; echo "no screenshots"; exit 1; }
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then
  cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-colour-on.png"
  cp "$work/shot-2.png" "$VANTAGE_KEEP_SHOTS/vantage-colour-off.png"
fi
"$check" colour "$work/shot-1.png" "$work" "$work/ready" on
"$check" colour "$work/shot-2.png" "$work" "$work/ready" off
"$check" verify "$work" 0.5
"$vantage" "$work/project.json" --screenshot "$work/shot.png" --frames 20
"$check" screenshot "$work/shot.png"
if [ -n "${VANTAGE_KEEP_SCREENSHOT:-}" ]; then cp "$work/shot.png" "$VANTAGE_KEEP_SCREENSHOT"; fi
