#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Formal equivalence of the Verilator-only forms in rtl/ (run by scripts/lint-rtl.sh).
# A module may have a form that exists only under `ifdef VERILATOR (one Verilator simulates faster,
# rtl/README.md "Verilator speed"); yosys reads each such file twice, with -DVERILATOR (gold) and
# without (gate: what synthesis sees), and proves every output and register input of the module
# equal (equiv_make, equiv_simple, equiv_induct, equiv_status -assert) at the parameter sets below.
#   scripts/rtl_equiv.sh [RTL_DIR]           check every file of RTL_DIR (default rtl/)
#   scripts/rtl_equiv.sh --self-test [DIR]   the check must FAIL on a copy of DIR (default rtl/)
#                                            whose Verilator-only forms are changed by one bit
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# Parameter sets per module (yosys -chparam); small instances: the forms are per lane.
params_for() {
  case "$1" in
    stereo_costs) echo "-chparam D 8 -chparam NB 62 -chparam F 2|-chparam D 8 -chparam NB 24 -chparam F 1" ;;
    *) echo "" ;;
  esac
}

# equiv_module DIR MODULE PARAMS LOG: 0 when the two forms are equivalent.
equiv_module() {
  local dir="$1" mod="$2" params="$3" log="$4" files f
  # The package first, then every other file (the module's submodules among them).
  files="$dir/stereo_pkg.sv"
  for f in "$dir"/*.sv; do [ "$(basename "$f")" = stereo_pkg.sv ] || files="$files $f"; done
  yosys -q -l "$log" -p "
    read_verilog -sv -DVERILATOR -I$dir $files
    hierarchy -top $mod $params; proc; opt_clean; rename -top gold; design -stash gold
    read_verilog -sv -I$dir $files
    hierarchy -top $mod $params; proc; opt_clean; rename -top gate; design -stash gate
    design -copy-from gold -as gold gold; design -copy-from gate -as gate gate
    equiv_make gold gate equiv; hierarchy -top equiv
    equiv_simple -seq 1; equiv_induct; equiv_status -assert" >/dev/null 2>&1
}

# check_dir DIR: checks every file with a Verilator-only form; prints one line each.
check_dir() {
  local dir="$1" status=0 n=0 f mod sets set log
  for f in "$dir"/*.sv; do
    grep -q '^`ifdef VERILATOR' "$f" || continue
    mod="$(basename "$f" .sv)"
    sets="$(params_for "$mod")"
    IFS='|' read -r -a list <<<"$sets"
    [ "${#list[@]}" -eq 0 ] && list=("")
    for set in "${list[@]}"; do
      n=$((n + 1))
      log="$(mktemp)"
      if equiv_module "$dir" "$mod" "$set" "$log"; then
        echo "rtl equivalence: $mod ($set): the Verilator form equals the synthesised one"
      else
        echo "rtl equivalence: $mod ($set): NOT EQUIVALENT (yosys log: $log)"
        status=1
        continue
      fi
      rm -f "$log"
    done
  done
  [ "$n" -eq 0 ] && echo "rtl equivalence: no Verilator-only forms in $dir"
  return "$status"
}

if [ "${1:-}" = "--self-test" ]; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  src="${2:-$root/rtl}"
  cp "$src"/*.sv "$src"/*.svh "$tmp"/
  # Flip bit 0 of the first assignment inside each `ifdef VERILATOR branch.
  changed=0
  for f in "$tmp"/*.sv; do
    grep -q '^`ifdef VERILATOR' "$f" || continue
    awk '/^`ifdef VERILATOR/ {inb=1} /^`(else|endif)/ {inb=0}
         inb && !done && /(<=|assign ).*;[ ]*$/ {sub(/;[ ]*$/, " ^ 1'"'"'b1;"); done=1} {print}' \
      "$f" >"$f.new" && mv "$f.new" "$f"
    changed=1
  done
  if [ "$changed" -eq 0 ]; then echo "rtl equivalence self-test: no Verilator-only forms"; exit 0; fi
  if check_dir "$tmp"; then
    echo "rtl equivalence self-test: FAILED (a changed form passed)"
    exit 1
  fi
  echo "rtl equivalence self-test: the changed forms fail, as they must"
  exit 0
fi
check_dir "${1:-$root/rtl}"
