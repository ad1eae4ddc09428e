#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `glasses flash` end to end on an in-memory device kept in a file (--device fake:FILE): keygen,
# sign (a synthetic .bit with a real header), inspect, write (plain lines and --json), the refusals
# before any erase, an interrupted write resumed, downgrade, rollback, a new image that does not
# come up, the service released and taken back (stand-in systemctl on PATH), and the JTAG hand-off
# (stand-in openFPGALoader on PATH that records its arguments).
#   test_flash_cli.sh GLASSES MAKE_TEST_BIT
set -u
glasses=$1
make_bit=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Under qemu-user (make test-arm) both programs are target binaries: run them through the emulator
# that tests/deploy/test_arm.sh names in GLASSES_TEST_EMULATOR (the kernel has no binfmt entry).
if [ -n "${GLASSES_TEST_EMULATOR:-}" ]; then
  for tool in glasses make_bit; do
    printf '#!/bin/sh\nexec %s "%s" "$@"\n' "$GLASSES_TEST_EMULATOR" "${!tool}" >"$work/$tool-target"
    chmod +x "$work/$tool-target"
    printf -v "$tool" '%s' "$work/$tool-target"
  done
fi
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# expect STATUS DESCRIPTION -- command...; the output is in $work/out
expect() {
  local want=$1 what=$2; shift 3
  "$@" >"$work/out" 2>&1
  local got=$?
  if [ "$got" != "$want" ]; then fail "$what: exit $got, expected $want"; sed 's/^/  | /' "$work/out"; fi
}
has() { grep -q -- "$1" "$work/out" || { fail "$2: output lacks '$1'"; sed 's/^/  | /' "$work/out"; }; }

# Stand-ins on PATH.
mkdir -p "$work/bin"
cat >"$work/bin/systemctl" <<'SH'
#!/bin/sh
echo "systemctl $*" >>"$STANDIN_LOG"
[ "$1" = "is-active" ] && exit 0
exit 0
SH
cat >"$work/bin/openFPGALoader" <<'SH'
#!/bin/sh
echo "openFPGALoader $*" >>"$STANDIN_LOG"
for last; do :; done
case " $* " in *" --dump-flash "*) head -c 256 /dev/zero | tr '\0' '\377' >"$last" ;; esac
exit 0
SH
chmod +x "$work/bin/systemctl" "$work/bin/openFPGALoader"
export PATH="$work/bin:$PATH" STANDIN_LOG="$work/standin.log"
: >"$STANDIN_LOG"

dev="fake:$work/glasses.flash"
trust=(--trust "$work/k.pub" --keys-dir "$work/no-keys")

# keygen: the secret with mode 0600, never overwritten.
expect 0 keygen -- "$glasses" flash keygen -o "$work/k.key"
[ "$(stat -c %a "$work/k.key")" = 600 ] || fail "keygen: the secret key is not mode 0600"
[ -f "$work/k.pub" ] || fail "keygen: no public key"
expect 2 "keygen again" -- "$glasses" flash keygen -o "$work/k.key"
has "never overwrites" "keygen again"

# sign: a synthetic .bit (real header) for the board's part and package.
"$make_bit" "$work/v1.bit" 6slx75fgg484 131072 0xB11D0001 1
"$make_bit" "$work/v2.bit" 6slx75fgg484 262144 0xB11D0002 2
"$make_bit" "$work/lx75t.bit" 6slx75tfgg484 65536 0xB11D0003 3
expect 0 "sign v1" -- "$glasses" flash sign "$work/v1.bit" -o "$work/v1.glimg" --version 1.0.0 --build-id 0xB11D0001 --key "$work/k.key"
expect 0 "sign v2" -- "$glasses" flash sign "$work/v2.bit" -o "$work/v2.glimg" --version 1.1.0 --build-id 0xB11D0002 --key "$work/k.key"
expect 2 "sign a .bit for the LX75T" -- "$glasses" flash sign "$work/lx75t.bit" -o "$work/t.glimg" --version 1.0.0 --build-id 3 --key "$work/k.key"
has "XC6SLX75T" "sign a .bit for the LX75T"
[ -e "$work/t.glimg" ] && fail "a refused sign left a file"
expect 0 inspect -- "$glasses" flash inspect "$work/v1.glimg" "${trust[@]}"
has "XC6SLX75 in FGG484" inspect
has "glasses_board_top" inspect
expect 2 "inspect with no trusted key" -- "$glasses" flash inspect "$work/v1.glimg" --no-builtin-key --keys-dir "$work/no-keys"
has "does not trust" "inspect with no trusted key"

# write: service released and taken back, plain lines, confirmed.
expect 0 "write v1" -- "$glasses" flash write "$work/v1.glimg" --device "$dev" "${trust[@]}" --plain --service
has "confirmed" "write v1"
has "write 100%" "write v1"
grep -q "systemctl stop glasses.service" "$STANDIN_LOG" || fail "write: glasses.service was not stopped"
[ "$(tail -1 "$STANDIN_LOG")" = "systemctl start glasses.service" ] || fail "write: the service was not started last"
grep -q "systemctl start glasses.service" "$STANDIN_LOG" || fail "write: glasses.service was not started again"
expect 0 "status" -- "$glasses" flash status --device "$dev" "${trust[@]}" --json --deep
python3 - "$work/out" <<'PY' || fail "status --json: not the new image verified in the update slot"
import json, sys
s = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert s["running_slot"] == "update" and s["running_build_id"] == "0xB11D0001", s
assert s["update"]["verified"] and s["boot_state"] == "update confirmed", s
PY

# Refused before anything is erased: a changed byte; the flash file must not change.
cp "$work/glasses.flash" "$work/before.flash"
python3 - "$work/v2.glimg" "$work/forged.glimg" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()); b[300] ^= 1; open(sys.argv[2], "wb").write(b)
PY
expect 2 "forged image" -- "$glasses" flash write "$work/forged.glimg" --device "$dev" "${trust[@]}" --plain
has "bad hash" "forged image"
cmp -s "$work/before.flash" "$work/glasses.flash" || fail "forged image: the flash changed"

# An interrupted write (the device goes away after 300 writes) resumes and skips what matched.
expect 1 "interrupted write" -- "$glasses" flash write "$work/v2.glimg" --device "$dev,fail-after=300" "${trust[@]}" --plain
has "unplugged" "interrupted write"
expect 0 "resumed write" -- "$glasses" flash write "$work/v2.glimg" --device "$dev" "${trust[@]}" --json
python3 - "$work/out" <<'PY' || fail "resumed write: --json lines or the skipped sectors are wrong"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
r = [l for l in lines if l["event"] == "result"][-1]
assert r["confirmed"] and r["sectors_skipped"] > 0 and r["sectors_written"] < r["sectors"], r
assert any(l["event"] == "progress" for l in lines)
PY

# The glasses speak: "updating, do not unplug" and the result (WAV files instead of ALSA here).
mkdir -p "$work/speech"
"$make_bit" "$work/v3.bit" 6slx75fgg484 65536 0xB11D0004 4
expect 0 "sign v3" -- "$glasses" flash sign "$work/v3.bit" -o "$work/v3.glimg" --version 1.2.0 --build-id 0xB11D0004 --key "$work/k.key"
expect 0 "write with speech" -- "$glasses" flash write "$work/v3.glimg" --device "$dev" "${trust[@]}" --plain --speech "wav:$work/speech"
[ "$(ls "$work/speech" | wc -l)" -ge 2 ] || fail "write with speech: fewer than two spoken messages"

# Versions only go up.
expect 2 "downgrade" -- "$glasses" flash write "$work/v1.glimg" --device "$dev" "${trust[@]}" --plain
has "downgrade" "downgrade"
expect 0 "downgrade allowed" -- "$glasses" flash write "$work/v1.glimg" --device "$dev" "${trust[@]}" --plain --allow-downgrade

# Rollback, then an image that configures but does not report its build id: rolled back.
expect 0 rollback -- "$glasses" flash rollback --device "$dev" "${trust[@]}" --plain
expect 0 "status after rollback" -- "$glasses" flash status --device "$dev" "${trust[@]}" --plain
has "golden image" "status after rollback"
has "golden only" "status after rollback"
expect 1 "broken image" -- "$glasses" flash write "$work/v2.glimg" --device "$dev,broken-update" "${trust[@]}" --plain
has "rolled back" "broken image"

# JTAG: the same checks, then openFPGALoader with the real option names.
: >"$STANDIN_LOG"
expect 2 "jtag forged" -- "$glasses" flash write "$work/forged.glimg" --jtag ft2232 "${trust[@]}" --plain
[ -s "$STANDIN_LOG" ] && fail "jtag forged: openFPGALoader ran for a refused image"
expect 0 "jtag write" -- "$glasses" flash write "$work/v1.glimg" --jtag ft2232 "${trust[@]}" --plain
grep -q -- "^openFPGALoader -c ft2232 --fpga-part xc6slx75fgg484 --write-flash --verify --file-type bin -o 4194304 " "$STANDIN_LOG" ||
  { fail "jtag write: no payload write at the update slot"; cat "$STANDIN_LOG"; }
grep -q -- "--dump-flash --file-size 256 -o 9502720 " "$STANDIN_LOG" || fail "jtag write: boot record copy A not read"

[ "$failures" = 0 ] && echo "all glasses flash command tests passed"
exit "$failures"
