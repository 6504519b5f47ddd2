#!/usr/bin/env bash
# The UML integration test of the SocketCAN backend (CTest label "integration").
#   run_uml_can.sh BIN_DIR CAN_REPLAY
# Boots Debian's user-mode Linux kernel on the host's root file system with init =
# uml_init.sh, which runs the real PF_CAN backend against an emulator process on vcan0..3.
# Then checks the guest's result file and decodes candump's recording with can_replay.
# Exits 77 (skipped) when linux.uml or its CAN modules are not installed.
# LOCOPUSH_UML_PERIOD_US sets the guest loop's period (default 10000: a UML system call costs
# about 75 us, and the guest's three processes make about 100 of them per period).
set -uo pipefail
bin=$(cd "$1" && pwd)
replay=$2
here=$(cd "$(dirname "$0")" && pwd)
uml=${LOCOPUSH_UML:-/usr/bin/linux.uml}

if [ ! -x "$uml" ]; then
  echo "skipped: $uml not found (Debian package user-mode-linux)"
  exit 77
fi
version=$("$uml" --version 2>/dev/null | tail -1)
if ! ls /usr/lib/uml/modules/*/kernel/drivers/net/can/vcan.ko >/dev/null 2>&1; then
  echo "skipped: no vcan.ko under /usr/lib/uml/modules"
  exit 77
fi

work=$(mktemp -d /tmp/locopush_uml.XXXXXX)
echo "UML kernel $version, work dir $work"
start=$(date +%s)
period=${LOCOPUSH_UML_PERIOD_US:+LOCOPUSH_UML_PERIOD_US=$LOCOPUSH_UML_PERIOD_US}
timeout 180 "$uml" mem=256M rootfstype=hostfs rootflags=/ rw con=null \
  init="$here/uml_init.sh" LOCOPUSH_UML_WORK="$work" LOCOPUSH_UML_BIN="$bin" $period \
  < /dev/null > "$work/boot.log" 2>&1
rc=$?
echo "guest ran $(( $(date +%s) - start )) s, linux.uml exit $rc"

fail() {
  echo "FAILED: $*"
  echo "--- boot.log (tail)"; tail -20 "$work/boot.log"
  echo "--- guest.txt"; cat "$work/guest.txt" 2>/dev/null
  exit 1
}
[ -f "$work/result.txt" ] || fail "no result file (guest did not run the test)"
cat "$work/result.txt"
grep -q "^result pass" "$work/result.txt" || fail "backend checks failed"

# candump saw the traffic on the real vcan interfaces: decode it.
[ -s "$work/candump.log" ] || fail "candump recorded nothing"
echo "--- candump excerpt"
grep -m3 ' vcan0 001#' "$work/candump.log"
grep -m3 ' vcan0 000#' "$work/candump.log"
grep -m2 ' vcan2 2000' "$work/candump.log"
"$replay" "$work/candump.log" > "$work/candump.csv" 2> "$work/candump_counts.txt" || fail "can_replay"
echo "--- can_replay of candump's log"
head -4 "$work/candump.csv"
cat "$work/candump_counts.txt"
grep DROPCOUNT "$work/candump.log" || echo "candump reported no dropped frames"
commands=$(grep -c ',command,' "$work/candump.csv")
replies=$(grep -c ',reply,' "$work/candump.csv")
errors=$(sed -n 's/.*error frames \([0-9]*\).*/\1/p' "$work/candump_counts.txt")
# candump is an observer with its own socket: allow it to miss a few frames under UML's load.
[ "$commands" -ge 11000 ] || fail "only $commands commands decoded"
[ "$replies" -ge 11000 ] || fail "only $replies replies decoded"
[ "$errors" -ge 3 ] || fail "only $errors error frames recorded"
# The backend's own log (its ring buffer, drained after the run) decodes the same way.
"$replay" "$work/backend.log" > "$work/backend.csv" 2> "$work/backend_counts.txt" || fail "can_replay backend log"
echo "backend log: $(cat "$work/backend_counts.txt")"
echo "PASSED: PF_CAN backend on vcan0..3 in $version"
rm -rf "$work"
