#!/usr/bin/env bash
# The paper's Figure 8 experiment for one panorama and one configuration: a short recording
# of the simulated run's first 120 s, a site authored from it (calibration from the opening
# hold, theta_SV estimated from the recording, automatic landmarks), then the whole run on
# the in-process simulator with the same seed, which begins exactly like the recording
# (tests/core/sim/simulator_prefix_test.cpp).
#
#   scripts/experiment.sh --panorama city --sensor fog --mode paper --minutes 40 --seed 1 \
#       --out /tmp/exp [--build-dir build] [--initial-azimuth-deg 30] [--landmarks 40]
set -euo pipefail

panorama="" sensor=fog mode=paper minutes=40 seed=1 out="" build=build azimuth=30 landmarks=40
while [[ $# -gt 0 ]]; do
  case "$1" in
    --panorama) panorama=$2; shift 2 ;;
    --sensor) sensor=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --minutes) minutes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --initial-azimuth-deg) azimuth=$2; shift 2 ;;
    --landmarks) landmarks=$2; shift 2 ;;
    *) echo "experiment.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$panorama" && -n "$out" ]] || {
  echo "usage: experiment.sh --panorama NAME|FILE --sensor fog|mems --mode paper|full" \
       "--minutes M --seed S --out DIR" >&2
  exit 2
}
root=$(cd "$(dirname "$0")/.." && pwd)
[[ "$panorama" == */* || "$panorama" == *.* ]] || panorama="$root/.cache/data/$panorama.exr"
[[ -f "$panorama" ]] || { echo "experiment.sh: panorama $panorama not found" >&2; exit 2; }
bin="$build/app"
for tool in vantage-sim vantage-site vantage-track; do
  [[ -x "$bin/$tool" ]] || { echo "experiment.sh: $bin/$tool missing (build first)" >&2; exit 2; }
done

mkdir -p "$out"
rec="$out/recording" site="$out/site.json" run="$out/run"
# The simulator's options, the same for the recording and the long run.
sim=(--panorama "$panorama" --sensor "$sensor" --seed "$seed" --initial-azimuth-deg "$azimuth")

# 1. The first 120 s as a recording (MJPG frames): long enough for the head to have looked
# everywhere, standing still, so that landmarks can be chosen all around.
rm -rf "$rec"
"$bin/vantage-sim" "${sim[@]}" --seconds 120 --frames avi --out "$rec" --quiet

# 2-3. The site: camera from the recording, calibration at 1.5 s into the 3 s opening hold.
rm -f "$site" "$site.bak"
"$bin/vantage-site" new --out "$site" --camera-from "$rec" --name "$(basename "$panorama")"
"$bin/vantage-site" calibrate "$site" --recording "$rec" --at-frame 45 \
  --initial-azimuth-deg "$azimuth"

# 3b. The sensor's latency against the camera, from the turns of the whole recording.
"$bin/vantage-site" estimate-latency "$site" --recording "$rec" --from-frame 45 --seconds 120

# 4. theta_SV from the recording, with the tilt drift model (docs/calibration.md): both
# simulated sensors have a slowly varying tilt error.
if ! "$bin/vantage-site" --help 2>/dev/null | grep -q estimate-theta-sv; then
  echo "experiment.sh: vantage-site estimate-theta-sv is missing (the calibration assistant" \
       "is not in this build); cannot estimate theta_SV" >&2
  exit 3
fi
# Where the recording's views do not show it well enough the estimate refuses; the landmark
# adjustment of step 5 then estimates it from the landmarks instead (docs/landmarks.md).
if ! theta_out=$("$bin/vantage-site" estimate-theta-sv "$site" --recording "$rec" \
    --tilt-knot-s 10 2>&1); then
  echo "$theta_out"
  grep -q "not observable" <<< "$theta_out" || exit 1
  echo "experiment.sh: theta_SV left to the landmark adjustment"
else
  echo "$theta_out"
fi

# 5. Landmarks from the hold on (the first ones are registered in the calibration view).
"$bin/vantage-site" auto-landmarks "$site" --recording "$rec" --count "$landmarks" \
  --from-frame 45 --seconds 120

# 6. The whole run on the simulator, same seed: its first 120 s are the recording's.
"$bin/vantage-track" --site "$site" --simulate "${sim[@]}" --minutes "$minutes" \
  --mode "$mode" --out "$run" --bench
echo "experiment.sh: results in $run (summary.json, error.svg)"
