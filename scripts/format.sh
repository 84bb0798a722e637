#!/usr/bin/env bash
# Formats every C++ file of the project with the repository's .clang-format.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
find app core ui bench tests examples \( -name '*.h' -o -name '*.cpp' -o -name '*.c' \) -print0 2>/dev/null |
  xargs -0 clang-format -i --style=file
