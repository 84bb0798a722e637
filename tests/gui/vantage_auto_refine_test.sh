#!/usr/bin/env bash
# Drives `vantage` in a window (run under xvfb-run by ctest) through tuning theta_SV from the
# image alone: capture R_ST^0 with Space during the hold (theta_SV 0), take the head by hand
# (H), pause at orientations tilted up, down and sideways (J/L, I/K, U/O held), auto-refine
# (F), screenshot (F12), save, quit. The simulator's truth is not looked at until the end:
# then the saved theta_SV must be within the bound measured for the demo model.
#   vantage_auto_refine_test.sh VANTAGE_EXE CHECK_EXE
# VANTAGE_KEEP_SCREENSHOT=PNG keeps the screenshot of the result; VANTAGE_AUTO_REFINE_SEED=S
# runs the simulator's seed S (another sensor mounting) instead of the demo's;
# VANTAGE_AUTO_REFINE_PROJECT=NAME another ready project of projects/ (courtyard).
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
# Measured on the demo (docs/calibration.md): errors of 0.01-0.07 deg with views like these.
bound_deg=${VANTAGE_AUTO_REFINE_BOUND_DEG:-0.12}

"$check" prepare "$work" 0 "${VANTAGE_AUTO_REFINE_PROJECT:-demo}"
if [ -n "${VANTAGE_AUTO_REFINE_SEED:-}" ]; then
  sed -i "s/\"seed\": 1,/\"seed\": $VANTAGE_AUTO_REFINE_SEED,/" "$work/project.json"
  grep -q "\"seed\": $VANTAGE_AUTO_REFINE_SEED," "$work/project.json"
fi
"$vantage" "$work/project.json" --ready-file "$work/ready" --shot-prefix "$work/shot" \
  >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame

xdotool mousemove --window "$win" 1100 790  # the loupe off the image
sleep 0.5
press() { xdotool key --delay 150 "$@"; }
# Holds KEY for SECONDS: the manual head turns 30 deg/s while a key is down.
hold() {
  xdotool keydown "$1"
  sleep "$2"
  xdotool keyup "$1"
}
press space  # capture during the 60 s hold
sleep 0.5
press h  # the head by hand, from where it is
sleep 0.3
# Around the buildings in front (the demo's at theta_VW^0 -70, the courtyard's garage at 0):
# each line turns the head, then pauses 1.2 s so that a still view is kept.
while read -r moves; do
  for m in $moves; do hold "${m%:*}" "${m#*:}"; done
  sleep 1.2
done <<'MOVES'
l:0.5 i:0.25 u:0.4
l:0.5 k:0.4 o:0.8
j:1.0 i:0.5
j:0.5 u:0.8
j:0.5 k:0.5
o:0.8
l:0.67 i:0.4
u:0.4 l:0.5
i:0.2 l:0.5 u:0.4
k:0.6 j:0.33
o:0.6 j:0.5 i:0.3
MOVES
press f  # auto-refine: the fit runs off the UI thread
sleep 4
press F12
sleep 0.5
press ctrl+s
sleep 0.5
press ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=
cat "$work/vantage.log"

[ -f "$work/shot-1.png" ] || { echo "no screenshot"; exit 1; }
if [ -n "${VANTAGE_KEEP_SCREENSHOT:-}" ]; then cp "$work/shot-1.png" "$VANTAGE_KEEP_SCREENSHOT"; fi
"$check" screenshot "$work/shot-1.png"
"$check" refined "$work" "$bound_deg"
