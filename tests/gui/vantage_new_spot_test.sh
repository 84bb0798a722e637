#!/usr/bin/env bash
# Drives `vantage` in a window (run under xvfb-run by ctest) through a new viewing spot with
# nothing prepared: from the demo, Ctrl+N, type the name, the folder and the courtyard
# panorama, the camera by its horizontal field of view, Enter. Then the written project and
# site must load as chosen, and the window must show the courtyard's view (the simulator's
# frame at the hold, correlated against the screenshot where the view draws the image).
# Prints the operator's actions and the time they took.
#   vantage_new_spot_test.sh VANTAGE_EXE CHECK_EXE PANORAMA
# VANTAGE_KEEP_SHOTS=DIR keeps the dialog's screenshot as DIR/vantage-new-spot.png.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/first_frame.sh"
vantage=$1
check=$2
panorama=$3
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export XDG_STATE_HOME="$work/state"
[ -f "$panorama" ] || { echo "no panorama $panorama (scripts/setup.sh extracts it)"; exit 1; }

# The demo (the tool's default) first, as an operator starts it: its first frame gives where
# the image view draws a 640 x 480 image, the new spot's size too.
"$vantage" --ready-file "$work/ready" --shot-prefix "$work/shot" >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame
xdotool mousemove --window "$win" 1100 790  # off the image: no loupe in the screenshot
sleep 0.5

actions=0
# Each action given frames of its own: a text field takes the characters typed before a Tab
# in the same frame (ImGui 1.86 handles characters and keys apart), and ctest may run this
# beside a test that keeps both cores busy. Keys are tapped, not held: the tool shows each
# press to ImGui for a frame, and a key held over a slow frame would repeat.
tap() { xdotool key "$1"; sleep 0.25; actions=$((actions + 1)); }
type_text() { xdotool type --delay 20 "$1"; sleep 0.25; actions=$((actions + 1)); }
start=$(date +%s.%N)
xdotool key ctrl+n
actions=$((actions + 1))
sleep 0.5
type_text "Courtyard"
tap Tab
type_text "$work/courtyard"
tap Tab
type_text "$panorama"
tap Tab  # width 640
tap Tab  # height 480
tap Tab  # horizontal field of view
type_text "60"
sleep 0.2
xdotool key F12  # the filled dialog, for the documentation
sleep 0.3
tap Return
# The spot opens: its name in the window's title, then its first frames.
for _ in $(seq 1 100); do
  xdotool search --name "^Courtyard - site.json - Vantage$" >/dev/null 2>&1 && break
  sleep 0.1
done
end=$(date +%s.%N)
if ! xdotool search --name "^Courtyard - site.json - Vantage$" >/dev/null; then
  cat "$work/vantage.log"
  if [ -n "${VANTAGE_KEEP_SHOTS:-}" ] && [ -f "$work/shot-1.png" ]; then
    cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-new-spot-failed.png"
  fi
  echo "the new spot did not open"
  exit 1
fi
sleep 1.0
xdotool key F12  # the new spot, aligning
sleep 0.5
xdotool key ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=
cat "$work/vantage.log"
awk -v a="$actions" -v s="$start" -v e="$end" \
  'BEGIN { printf "new spot: %d operator actions, %.1f s from Ctrl+N to the spot open\n", a, e - s }'

[ -f "$work/shot-1.png" ] && [ -f "$work/shot-2.png" ] || { echo "no screenshots"; exit 1; }
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-new-spot.png"; fi
"$check" newspot "$work/courtyard" Courtyard 60 "$panorama"
"$check" view "$work/shot-2.png" "$work/courtyard" "$work/ready"
