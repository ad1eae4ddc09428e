#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Static checks: clang-format on project C++ (no changes, report only), the SPDX line in every
# source file, and (when the RTL exists) verilator --lint-only -Wall.
set -euo pipefail
build="${1:-build}"
cd "$(dirname "$0")/.."
status=0

mapfile -t cxx < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' '*.cc' | grep -v '^build')
if [ ${#cxx[@]} -gt 0 ]; then
  if ! clang-format --dry-run --Werror "${cxx[@]}" 2>/tmp/glasses-format.txt; then
    echo "lint: clang-format differences (run 'make format'):"
    grep -E '^[^ ].*error' /tmp/glasses-format.txt | cut -d: -f1 | sort -u | sed 's/^/  /'
    status=1
  fi
fi

mapfile -t sources < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' '*.sv' '*.svh' '*.v' '*.sh' '*.cmake' 'CMakeLists.txt' '*.py' | grep -v '^build')
for f in "${sources[@]}"; do
  if ! head -n 3 "$f" | grep -q 'SPDX-License-Identifier: Apache-2.0'; then
    echo "lint: $f has no SPDX line"
    status=1
  fi
done

if [ -f rtl/Makefile.lint ] || ls rtl/*.sv >/dev/null 2>&1; then
  if [ -x scripts/lint-rtl.sh ]; then bash scripts/lint-rtl.sh || status=1; fi
fi
[ $status -eq 0 ] && echo "lint: clean"
exit $status
