#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# Static instruction counts of the fast engine's hot loops for targets this machine cannot run
# under callgrind (AVX-512 with native byte popcount, Arm NEON): compiles fast_kernels.cpp with
# clang for one static Highway target and -DGLASSES_MCA=D (llvm-mca region markers around each
# stage's loop body, 9x7 census, D disparities only), then runs llvm-mca-14 on every region.
# Prints, per region: instructions per iteration and llvm-mca's block reciprocal throughput.
#
#   tests/bench/engine_mca.sh [D] [OUTDIR]     (D = 64 by default; docs/engine-cost.md)
set -euo pipefail
D=${1:-64}
OUT=${2:-${TMPDIR:-/tmp}/engine_mca}
HERE=$(cd "$(dirname "$0")/../.." && pwd)
SRC=$HERE/host/stereo/src
mkdir -p "$OUT/inc"
# Highway's headers are architecture independent; expose only them, so that the cross compile does
# not pick up the host's other headers from /usr/include.
ln -sfn /usr/include/hwy "$OUT/inc/hwy"
for tool in g++ aarch64-linux-gnu-g++ llvm-mca-14 python3; do
  command -v $tool >/dev/null || { echo "engine_mca.sh: $tool is not installed" >&2; exit 1; }
done
common=(-std=c++20 -O3 -DNDEBUG -S -DGLASSES_MCA="$D" -DHWY_COMPILE_ONLY_STATIC=1 -I"$SRC"
  -I"$HERE/host/stereo/include")
# The build's compiler (GCC 12), so that the counts are of the code that runs: name, compiler, flags.
compile() {
  local name=$1 cxx=$2; shift 2
  if [ ! -s "$OUT/$name.s" ] || [ "$SRC/fast_kernels.cpp" -nt "$OUT/$name.s" ]; then
    $cxx "${common[@]}" "$@" "$SRC/fast_kernels.cpp" -o "$OUT/$name.s"
  fi
}
compile avx3_dl g++ -march=icelake-server -mavxvnni
compile neon aarch64-linux-gnu-g++ -march=armv8-a -isystem "$OUT/inc"
# Each region's instructions into its own file. A rotated loop puts the region's end above its
# begin: then the region is the text from the begin to the first unconditional jump, plus the block
# that ends at the end marker. Labels, directives and the markers themselves are dropped.
extract() {
  python3 - "$1" "$2" <<'PY'
import re, sys
asm, outdir = sys.argv[1], sys.argv[2]
lines = open(asm).read().split('\n')
marks = {}
for i, l in enumerate(lines):
    m = re.search(r'LLVM-MCA-(BEGIN|END) (\S+)', l)
    if m: marks.setdefault(m.group(2), {}).setdefault(m.group(1), i)
def instr(l):
    t = l.strip()
    return t and not t.startswith(('.', '#', '//', ';')) and not re.match(r'^[\w.$]+:', t)
def is_jump(t):
    return re.match(r'^(jmp|b)\s', t) is not None
for name, m in marks.items():
    if 'BEGIN' not in m or 'END' not in m: continue
    b, e = m['BEGIN'], m['END']
    body = []
    if b < e:
        body = [lines[i] for i in range(b + 1, e) if instr(lines[i])]
    else:
        i = b + 1
        while i < len(lines):
            if instr(lines[i]):
                body.append(lines[i])
                if is_jump(lines[i].strip()): break
            i += 1
        j = e
        while j > 0 and not re.match(r'^[\w.$]+:', lines[j].strip()): j -= 1
        body += [lines[k] for k in range(j + 1, e) if instr(lines[k])]
    open('%s/%s.s' % (outdir, name), 'w').write('\n'.join(body) + '\n')
    print(name)
PY
}
report() {
  local name=$1 cpu=$2 triple=$3
  mkdir -p "$OUT/$name.regions"
  for region in $(extract "$OUT/$name.s" "$OUT/$name.regions"); do
    llvm-mca-14 -mtriple="$triple" -mcpu="$cpu" -iterations=100 "$OUT/$name.regions/$region.s" \
      2>/dev/null | awk -v t="$name" -v c="$cpu" -v r="$region" '
        /^Iterations:/ { it = $2 }
        /^Instructions:/ { ins = $2 }
        /^Total Cycles:/ { cyc = $3 }
        /^Block RThroughput:/ { printf "%s %s %s %.1f %.1f %s\n", t, c, r, ins / it, cyc / it, $3 }'
  done
}
{
  report avx3_dl icelake-server x86_64-linux-gnu
  report neon cortex-a55 aarch64-linux-gnu
  report neon cortex-a72 aarch64-linux-gnu
} >"$OUT/regions.txt"
# Per pixel: every region's count times how often it runs per pixel (lanes: u8 and u16 lanes of
# the target's vectors; census: 2 images x 7.75 planes of 8 neighbours per u8 vector of pixels).
python3 - "$OUT/regions.txt" "$D" <<'PY'
import sys, collections
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
D = int(sys.argv[2])
lanes = {'avx3_dl': (64, 32), 'neon': (16, 8)}
per = {'census-plane0': lambda n8, n16: 2 * 7.75 / n8, 'pixel-head': lambda n8, n16: 1,
       'd-sweep': lambda n8, n16: 1, 'pixel-tail': lambda n8, n16: 1,
       'select8-reduce': lambda n8, n16: 1 / 8, 'select-winner': lambda n8, n16: 1,
       'subpixel': lambda n8, n16: 1, 'subpixel8': lambda n8, n16: 1 / 8,
       'lr-merge': lambda n8, n16: 1 / n16, 'lr-check': lambda n8, n16: 1,
       'lr-check8': lambda n8, n16: 1 / 8, 'median': lambda n8, n16: 1 / n16}
print('%-8s %-15s %-15s %10s %11s %12s %10s %10s' % ('target', 'mca-cpu', 'region', 'instr/iter',
      'cycles/iter', 'rthroughput', 'iter/pixel', 'cyc/pixel'))
tot = collections.defaultdict(lambda: [0.0, 0.0])
for t, c, r, ins, cyc, rt in rows:
    n8, n16 = lanes[t]
    f = per[r](n8, n16)
    tot[(t, c)][0] += float(ins) * f
    tot[(t, c)][1] += float(cyc) * f
    print('%-8s %-15s %-15s %10s %11s %12s %10.4f %10.2f' % (t, c, r, ins, cyc, rt, f, float(cyc) * f))
print()
print('D%d, per pixel of the row loop (rectification/copy, path clearing and per-row set-up not '
      'included):' % D)
for (t, c), (i, cy) in tot.items():
    print('%-8s %-15s %7.1f instructions %7.1f cycles per pixel' % (t, c, i, cy))
PY
