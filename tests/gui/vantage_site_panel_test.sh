#!/usr/bin/env bash
# Drives the Site panel of `vantage` in a window (run under xvfb-run by ctest): on a copy of
# the demo, S opens it with the keyboard in the camera's field of view; type 60 and Enter
# (the camera changes, the source restarts through it); S twice and four Tabs reach the
# model field: type a copy of the demo's model and Enter (added); Ctrl+S, Ctrl+Q. Then the
# saved site and project must hold both changes, and the screenshot must show the view
# through the new camera.
#   vantage_site_panel_test.sh VANTAGE_EXE CHECK_EXE MODEL
# VANTAGE_KEEP_SHOTS=DIR keeps the panel's screenshot as DIR/vantage-site-panel.png.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/first_frame.sh"
vantage=$1
check=$2
model=$3
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export XDG_STATE_HOME="$work/state"

"$check" prepare "$work"
mkdir -p "$work/models"
cp "$model" "$work/models/second.gltf"
"$vantage" "$work/project.json" --ready-file "$work/ready" --shot-prefix "$work/shot" \
  >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame
xdotool mousemove --window "$win" 1100 790  # off the image: no loupe in the screenshot
sleep 0.5

# Keys are tapped with time between them: ImGui 1.86 takes characters and keys apart, and
# ctest may run this beside a test that keeps both cores busy.
actions=0
tap() { xdotool key "$1"; sleep 0.3; actions=$((actions + 1)); }
type_text() { xdotool type --delay 20 "$1"; sleep 0.3; actions=$((actions + 1)); }
tap s               # the Site panel, the keyboard in the horizontal field of view
type_text "60"
tap Return          # apply: the camera changes, the source restarts through it
sleep 1.0
tap s               # hide and show again: the field of view has the keyboard again
tap s
for _ in 1 2 3 4; do tap Tab; done  # v fov, panorama, seed, the model field
type_text "$work/models/second.gltf"
tap Return          # add the model
sleep 1.0
xdotool key F12     # the panel with both changes, for the documentation and the check
sleep 0.5
tap ctrl+s
tap ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=
cat "$work/vantage.log"
echo "site panel: $actions operator actions"
[ -f "$work/shot-1.png" ] || { echo "no screenshot"; exit 1; }
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then
  cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-site-panel.png"
fi
"$check" sitepanel "$work" 60 "$work/models/second.gltf" "$work/shot-1.png" "$work/ready"
