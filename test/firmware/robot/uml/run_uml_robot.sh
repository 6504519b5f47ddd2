#!/usr/bin/env bash
# locopush_robot on real SocketCAN: boots Debian's user-mode Linux kernel (as
# test/integration/run_uml_can.sh does) with vcan0..vcan4, the motor emulator on the four leg
# buses and a pty for the mocap, and runs the robot program there: --check must pass, a 1 s
# run must end in Damping with its report and its logs (a CSV row per tick, the CAN frames in
# candump -l format), and SIGINT must stop an open-ended run.
#   run_uml_robot.sh ROBOT_EXE EMULATOR_EXE INSMOD_EXE PATH_CSV
# Exits 77 (skipped) when linux.uml or its CAN modules are not installed.
set -uo pipefail
uml=${LOCOPUSH_UML:-/usr/bin/linux.uml}
if [ ! -x "$uml" ]; then echo "skipped: $uml not found"; exit 77; fi
if ! ls /usr/lib/uml/modules/*/kernel/drivers/net/can/vcan.ko >/dev/null 2>&1; then
  echo "skipped: no vcan.ko under /usr/lib/uml/modules"; exit 77
fi
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/locopush_uml_robot.XXXXXX)
echo "work dir $work"
timeout 200 "$uml" mem=256M rootfstype=hostfs rootflags=/ rw con=null \
  init="$here/uml_robot_init.sh" LOCOPUSH_UML_WORK="$work" LOCOPUSH_ROBOT="$1" \
  LOCOPUSH_EMULATOR="$2" LOCOPUSH_INSMOD="$3" LOCOPUSH_PATH_CSV="$4" \
  < /dev/null > "$work/boot.log" 2>&1
echo "linux.uml exit $?"
for f in check run sigint; do
  echo "--- $f"; cat "$work/$f.txt" 2>/dev/null
done
fail() { echo "FAILED: $*"; echo "--- guest.txt"; tail -40 "$work/guest.txt"; exit 1; }
grep -q "^check exit 0" "$work/check.txt" || fail "--check did not pass on vcan"
grep -q "devices ok" "$work/check.txt" || fail "--check did not report the devices ok"
grep -q "^run exit 0" "$work/run.txt" || fail "the 1 s run did not end cleanly"
grep -q "^loop: stopped after" "$work/run.txt" || fail "no loop report"
grep -q "^mode: damping" "$work/run.txt" || fail "the run did not end in damping"
grep -q "^heap after start: 0 allocations" "$work/run.txt" || fail "heap calls after start"
grep -q "^link motors .*received [1-9]" "$work/run.txt" || fail "no motor replies over SocketCAN"
# The logs of the 1 s run: a row per tick run, and both directions of the motor traffic.
ticks=$(sed -n 's/^loop: stopped after \([0-9]*\) ticks.*/\1/p' "$work/run.txt")
rows=$(($(wc -l < "$work/run.csv") - 1))
[ -n "$ticks" ] && [ "$rows" -eq "$ticks" ] || fail "run.csv has $rows rows for $ticks ticks"
head -1 "$work/run.csv" | grep -q "^t_s,mode,fault," || fail "run.csv has no header"
grep -q "^log: $ticks rows to .*, dropped by the ring 0, lost to write errors 0" "$work/run.txt" ||
  fail "the drain did not write every row"
grep -q "^log: [1-9][0-9]* CAN frames to .*, dropped by the ring 0" "$work/run.txt" || fail "no CAN frames logged"
grep -Eq '^\([0-9]+\.[0-9]{6}\) vcan0 [0-9A-F]{3}#[0-9A-F]*$' "$work/can.log" || fail "can.log has no vcan0 lines"
bad=$(grep -Evc '^\([0-9]+\.[0-9]{6}\) vcan[0-4] [0-9A-F]{3,8}#[0-9A-FR]*$' "$work/can.log")
[ "$bad" -eq 0 ] || fail "can.log has $bad lines not in candump -l format"
[ "$(cut -d' ' -f2 "$work/can.log" | sort -u | grep -c 'vcan[0-3]')" -eq 4 ] || fail "can.log lacks a leg bus"
grep -q "^sigint exit 0" "$work/sigint.txt" || fail "SIGINT did not stop the run cleanly"
grep -q "stopped by signal 2" "$work/sigint.txt" || fail "the stop was not the signal's"
echo "pass"
