#!/usr/bin/env bash
# Installs the Debian packages Vantage needs (only the missing ones), extracts the CC0
# panoramas from Debian's blender-data into .cache/data, then configures and builds.
# --sanitize configures a new build folder with clang (ASan + UBSan): clang compiled two
# of its files instrumented in 55 and 79 % of gcc's time, and the fuzzers (built there too,
# scripts/fuzz.sh) need clang anyway.
#
#   scripts/setup.sh [--build-dir DIR] [--sanitize] [--no-gui] [--no-build]
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir="$root/build"
cmake_args=()
sanitize=0
do_build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$(realpath -m "$2"); shift 2 ;;
    --sanitize) sanitize=1
      cmake_args+=(-DVANTAGE_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug -DVANTAGE_BUILD_BENCH=OFF
        -DVANTAGE_BUILD_FUZZERS=ON); shift ;;
    --no-gui) cmake_args+=(-DVANTAGE_BUILD_GUI=OFF); shift ;;
    --no-build) do_build=0; shift ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

packages=(cmake ninja-build g++ pkg-config clang-format libglfw3-dev libopencv-dev
  libeigen3-dev libimgui-dev libtinygltf-dev nlohmann-json3-dev libcli11-dev libgtest-dev
  libgmock-dev libbenchmark-dev xvfb xauth libgl1-mesa-dri xdotool python3 python3-jsonschema)
[ "$sanitize" -eq 0 ] || packages+=(clang libclang-rt-14-dev lld)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq \
    -o DPkg::Lock::Timeout=600 "${missing[@]}" >/dev/null
fi

# Panoramas for the demo and the tests: city.exr (Portland rooftop), courtyard.exr and
# sunset.exr, CC0 (Poly Haven), from blender-data without installing its 31 MB.
data_dir="$root/.cache/data"
if [ ! -f "$data_dir/city.exr" ]; then
  echo "setup: extracting panoramas from blender-data into $data_dir"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  (cd "$tmp" && apt-get download blender-data >/dev/null 2>&1) || {
    [ "$(id -u)" -eq 0 ] && apt-get update -qq && (cd "$tmp" && apt-get download blender-data >/dev/null)
  }
  dpkg -x "$tmp"/blender-data_*.deb "$tmp/x"
  mkdir -p "$data_dir"
  src="$tmp/x/usr/share/blender/datafiles/studiolights/world"
  cp "$src"/city.exr "$src"/courtyard.exr "$src"/sunset.exr "$src"/license.txt "$data_dir/"
fi

[ "$do_build" -eq 1 ] || exit 0
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  compiler=()
  [ "$sanitize" -eq 0 ] || compiler=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)
  cmake -S "$root" -B "$build_dir" -G Ninja "${compiler[@]}" "${cmake_args[@]}" >/dev/null
elif [ ${#cmake_args[@]} -gt 0 ]; then
  cmake -S "$root" -B "$build_dir" "${cmake_args[@]}" >/dev/null
fi
cmake --build "$build_dir" -j "$(nproc)"
