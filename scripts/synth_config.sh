# SPDX-License-Identifier: Apache-2.0
# Sourced by scripts/synth.sh, synth_board.sh and synth_stages.sh: one synthesis configuration
# name, WxH_D<d>[_<cw>x<ch>][_F<f>] (size, disparities, Census window (9x7), folding F (1)), into
# the variables w h d win cw ch fold rr. rr: the rectify ring rows the shipped glasses
# calibrations need (glasses-320x240: 20, glasses-752x480: 41; rtl/README.md, "Rectify").
# Usage: synth_parse_config SCRIPT_NAME CONFIG   (exits 2 with one line on a bad name)
synth_parse_config() {
  local script="$1" cfg="$2" p
  local -a parts
  IFS=_ read -r -a parts <<< "$cfg"
  local size="${parts[0]}"
  w="${size%x*}"; h="${size#*x}"; d=""; win="9x7"; fold=1
  for p in "${parts[@]:1}"; do
    case "$p" in
      D*) d="${p#D}" ;;
      F*) fold="${p#F}" ;;
      *x*) win="$p" ;;
      *) echo "$script: config $cfg: unknown part '$p' (WxH_D<d>[_<cw>x<ch>][_F<f>])" >&2; exit 2 ;;
    esac
  done
  if [ -z "$d" ]; then echo "$script: config $cfg has no _D<d>" >&2; exit 2; fi
  cw="${win%x*}"; ch="${win#*x}"
  rr=42; if [ "$h" -le 240 ]; then rr=20; fi
}
