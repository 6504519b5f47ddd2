#!/bin/sh
# PID 1 of the user-mode Linux guest booted by run_uml_can.sh. The guest's root is the host's
# file system (hostfs); the kernel passes LOCOPUSH_UML_WORK, LOCOPUSH_UML_BIN (and optionally
# LOCOPUSH_UML_PERIOD_US) from its
# command line as environment variables. Loads CAN and vcan, creates vcan0..vcan3, records
# them with candump, runs the motor emulator and the backend test, and powers off.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
W=$LOCOPUSH_UML_WORK
B=$LOCOPUSH_UML_BIN
exec > "$W/guest.txt" 2>&1
set -x

mount -t proc proc /proc
mount -t sysfs sysfs /sys
M=/usr/lib/uml/modules/$(uname -r)/kernel
"$B/uml_insmod" "$M/net/can/can.ko" "$M/net/can/can-raw.ko" \
  "$M/drivers/net/can/dev/can-dev.ko" "$M/drivers/net/can/vcan.ko" || echo "result fail: modules" > "$W/result.txt"
for i in 0 1 2 3; do
  ip link add dev vcan$i type vcan && ip link set up vcan$i
done
ip -details link show type vcan

# Every data and error frame on every vcan, in candump -l format. candump lags behind under
# UML's load: give it a deep socket buffer (-d reports drops, as DROPCOUNT lines) and let it
# end by itself 5 s after the last frame, when it has logged them all.
echo 16777216 > /proc/sys/net/core/rmem_max
echo 16777216 > /proc/sys/net/core/rmem_default
candump -d -r 16777216 -T 5000 -L any,0:0,#FFFFFFFF > "$W/candump.log" &
DUMP=$!
"$B/can_motor_emulator" vcan0 vcan1 vcan2 vcan3 &
EMU=$!
sleep 0.3
"$B/can_integration_test" --emulator-pid $EMU --result "$W/result.txt" --log "$W/backend.log" \
  --period-us "${LOCOPUSH_UML_PERIOD_US:-10000}"
echo "test exit $?"
kill $EMU
wait
sync
echo o > /proc/sysrq-trigger
sleep 10
