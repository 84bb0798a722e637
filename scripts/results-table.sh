#!/usr/bin/env bash
# Runs scripts/experiment.sh for every panorama, sensor and seed given, two at a time, and
# prints the results table of docs/results.md: one row per run, none left out.
#
#   scripts/results-table.sh --out /tmp/table [--build-dir build] [--minutes 40] \
#       [--panoramas "city courtyard sunset"] [--seeds "1 2 3"] [--sensors "fog mems"] \
#       [--mode full] [--landmarks 40] [--jobs 2]
set -euo pipefail

out="" build=build minutes=40 panoramas="city courtyard sunset" seeds="1 2 3"
sensors="fog mems" mode=full jobs=2 landmarks=40
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --minutes) minutes=$2; shift 2 ;;
    --panoramas) panoramas=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --sensors) sensors=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --landmarks) landmarks=$2; shift 2 ;;
    *) echo "results-table.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$out" ]] || { echo "usage: results-table.sh --out DIR [options]" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"

runs=()
for p in $panoramas; do
  for sensor in $sensors; do
    for seed in $seeds; do runs+=("$p $sensor $seed"); done
  done
done
printf '%s\n' "${runs[@]}" | xargs -P "$jobs" -L 1 bash -c '
  dir="$0/$1-$2-'"$mode"'-n'"$landmarks"'-s$3"
  if "'"$root"'/scripts/experiment.sh" --panorama "$1" --sensor "$2" --seed "$3" \
      --mode '"$mode"' --minutes '"$minutes"' --landmarks '"$landmarks"' --build-dir "'"$build"'" --out "$dir" \
      > "$dir.log" 2>&1; then echo "done $dir"; else echo "FAILED $dir (see $dir.log)"; fi
' "$out"

echo
echo "| panorama | sensor | seed | mode | landmarks | corrected median / p95 / p99 / max px | without correction p99 px | frames with a landmark in view | landmarks' largest error deg | theta_SV (truth) | cost median / p99 us | frames/s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for run in "${runs[@]}"; do
  set -- $run
  dir="$out/$1-$2-$mode-n$landmarks-s$3"
  python3 - "$dir" "$1" "$2" "$3" "$mode" "$root" <<'PY'
import json, re, subprocess, sys
d, pano, sensor, seed, mode, root = sys.argv[1:]
# theta_SV as the site ends with it: the adjustment's when it took one, else estimate-theta-sv's
try:
    s = json.load(open(d + "/run/summary.json"))
except (OSError, ValueError):
    print("| %s | %s | %s | %s | | failed: %s | | | | | | |" % (pano, sensor, seed, mode,
          (re.findall(r"vantage-site: (.*)", open(d + ".log").read()) or ["see " + d + ".log"])[-1]))
    sys.exit(0)
c, u = s["corrected"], s["uncorrected"]
log = open(d + ".log").read()
truth = re.search(r"theta_SV (-?[0-9.]+)", log)
est = re.findall(r"theta_SV (-?[0-9.]+) deg \(std", log)  # the last one is the site's
lm = subprocess.run([sys.executable, root + "/scripts/landmark-truth.py", d + "/site.json",
                     d + "/recording"], capture_output=True, text=True).stdout
worst = re.search(r"max ([0-9.]+) deg", lm)
print("| %s | %s | %s | %s | %d | %.2f / %.2f / %.2f / %.2f | %.1f | %.0f%% | %s | %s (%s) | %.0f / %.0f | %.0f |" % (
    pano, sensor, seed, mode, s["landmarks"], c["median_px"], c["p95_px"], c["p99_px"], c["max_px"],
    u["p99_px"], 100.0 * s["frames_with_landmark_visible"] / s["frames"],
    worst.group(1) if worst else "?", est[-1] if est else "?",
    truth.group(1) if truth else "?", s["cost_us_median"], s["cost_us_p99"],
    s["frames_per_s"]))
PY
done
