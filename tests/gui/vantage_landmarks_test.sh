#!/usr/bin/env bash
# Drives `vantage` in a window (run under xvfb-run by ctest) through landmark authoring:
# capture R_ST^0 with Space during the hold, set theta_SV to the simulated mounting's with
# the arrows, switch to landmarks mode (A), click textured points of the view (the tool
# snaps each click to the corner nearby), screenshot (F12), live verification (V) with an
# injected drift (D), screenshot, export the site file (Ctrl+E, Enter), save, quit. Then the
# exported site must validate with >= 4 landmarks, and vantage-track on another seed of the
# simulator (the project's settings and the same sensor mounting, the same hardware; a 5 s
# hold so that the head looks around for most of the 40 s) must correct the drift.
#   vantage_landmarks_test.sh VANTAGE_EXE CHECK_EXE TRACK_EXE
# VANTAGE_KEEP_SHOTS=DIR keeps the two screenshots as DIR/vantage-landmarks.png and
# DIR/vantage-verification.png.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/first_frame.sh"
vantage=$1
check=$2
track=$3
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export XDG_STATE_HOME="$work/state"
# Measured: p99 3.74 px corrected (4.59 uncorrected) over the run; 0.96 px (4.81) where a landmark
# is used; the landmarks cover 30 deg of the full circle the head turns through.
bound_px=${VANTAGE_TRACK_BOUND_PX:-4.2}
bound_in_view_px=${VANTAGE_TRACK_IN_VIEW_BOUND_PX:-1.5}

"$check" prepare "$work"
"$check" corners "$work" 6 >"$work/corners.txt"
read -r roll pitch azimuth theta_tw theta_sv panorama < <("$check" mounting "$work")
"$vantage" "$work/project.json" --ready-file "$work/ready" --shot-prefix "$work/shot" \
  >"$work/vantage.log" 2>&1 &
pid=$!
wait_for_first_frame
read -r _ image_x image_y scale <"$work/ready"

sleep 0.5
press() { xdotool key --delay 150 "$@"; }
press space  # capture during the 60 s hold
sleep 0.5
# theta_SV to the true mounting's, to 0.05 deg, in 0.1 deg steps.
steps=$(awk -v t="$theta_sv" 'BEGIN { s = t / 0.1; printf "%d", (s < 0 ? s - 0.5 : s + 0.5) }')
key=Right
if [ "$steps" -lt 0 ]; then key=Left; steps=$((-steps)); fi
for _ in $(seq 1 "$steps"); do press "$key"; done
sleep 0.3
press a  # landmarks mode
sleep 0.5
while read -r px py; do
  # A click 1.5 px off the corner: the tool's refinement snaps it back.
  sx=$(awk -v x="$image_x" -v p="$px" -v s="$scale" 'BEGIN { printf "%d", x + (p + 2.0) * s }')
  sy=$(awk -v y="$image_y" -v p="$py" -v s="$scale" 'BEGIN { printf "%d", y + (p + 1.5) * s }')
  xdotool mousemove --window "$win" "$sx" "$sy"
  sleep 0.3
  xdotool click 1
  sleep 0.4
done <"$work/corners.txt"
xdotool mousemove --window "$win" 1100 790  # the loupe off the image for the screenshots
sleep 0.5
press F12  # the landmark view
sleep 0.5
press v  # live verification
sleep 3
press d  # inject drift: the matches pull the overlay back
sleep 1.5
press d
sleep 0.3
press F12  # the verification view, right after the second injection
sleep 0.5
press v
sleep 0.3
press ctrl+e
sleep 0.5
xdotool keydown Return
sleep 0.2
xdotool keyup Return
sleep 0.5
press ctrl+s
sleep 0.5
press ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then cat "$work/vantage.log"; echo "vantage did not quit"; exit 1; fi
wait "$pid" || { cat "$work/vantage.log"; echo "vantage failed"; exit 1; }
pid=
cat "$work/vantage.log"

[ -f "$work/shot-1.png" ] && [ -f "$work/shot-2.png" ] || { echo "no screenshots"; exit 1; }
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then
  cp "$work/shot-1.png" "$VANTAGE_KEEP_SHOTS/vantage-landmarks.png"
  cp "$work/shot-2.png" "$VANTAGE_KEEP_SHOTS/vantage-verification.png"
fi
"$check" screenshot "$work/shot-1.png"
exported="$work/site-export.json"
"$check" landmarks "$exported" 4
"$track" --site "$exported" --simulate --panorama "$panorama" --seed 7 --seconds 40 \
  --sensor fog --initial-azimuth-deg -70 --hold-s 5 --tilt-error-deg 0 \
  --sensor-param "mountSV={\"rollDeg\":$roll,\"pitchDeg\":$pitch,\"azimuthDeg\":$azimuth}" \
  --sensor-param "thetaTWDeg=$theta_tw" --out "$work/track" --quiet
if [ -n "${VANTAGE_KEEP_SHOTS:-}" ]; then cp -r "$exported" "$work/track" "$VANTAGE_KEEP_SHOTS/"; fi
"$check" track "$work/track" "$bound_px" "$bound_in_view_px"
