#!/bin/sh
# PID 1 of the guest booted by run_uml_robot.sh (environment from the kernel command line).
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
W=$LOCOPUSH_UML_WORK
exec > "$W/guest.txt" 2>&1
set -x
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devpts devpts /dev/pts
M=/usr/lib/uml/modules/$(uname -r)/kernel
"$LOCOPUSH_INSMOD" "$M/net/can/can.ko" "$M/net/can/can-raw.ko" \
  "$M/drivers/net/can/dev/can-dev.ko" "$M/drivers/net/can/vcan.ko"
for i in 0 1 2 3 4; do
  ip link add dev vcan$i type vcan && ip link set up vcan$i
done
"$LOCOPUSH_EMULATOR" vcan0 vcan1 vcan2 vcan3 &
EMU=$!
# A pty stands in for the mocap UART (nothing is sent on it: the firmware waits for sensors).
python3 -c 'import os, pty, sys, time
m, s = pty.openpty()
open(sys.argv[1], "w").write(os.ttyname(s))
time.sleep(150)' "$W/tty" &
PTY=$!
for i in 1 2 3 4 5 6 7 8 9 10; do [ -s "$W/tty" ] && break; sleep 0.2; done
cat > "$W/robot.conf" <<CONF
can_fr = vcan0
can_fl = vcan1
can_rr = vcan2
can_rl = vcan3
can_imu = vcan4
mocap_device = $(cat "$W/tty")
path_file = $LOCOPUSH_PATH_CSV
realtime = best_effort
priority = 0
duration_s = 1
CONF
"$LOCOPUSH_ROBOT" --config "$W/robot.conf" --check > "$W/check.txt" 2>&1
echo "check exit $?" >> "$W/check.txt"
# The 1 s run also logs: the firmware's rows and every CAN frame (the drain thread).
{ cat "$W/robot.conf"; echo "log_csv = $W/run.csv"; echo "can_log = $W/can.log"; } > "$W/run.conf"
"$LOCOPUSH_ROBOT" --config "$W/run.conf" > "$W/run.txt" 2>&1
echo "run exit $?" >> "$W/run.txt"
sed -e 's/^duration_s = 1/duration_s = 0/' "$W/robot.conf" > "$W/open.conf"
"$LOCOPUSH_ROBOT" --config "$W/open.conf" > "$W/sigint.txt" 2>&1 &
ROBOT=$!
sleep 1.5
kill -INT $ROBOT
wait $ROBOT
echo "sigint exit $?" >> "$W/sigint.txt"
kill $EMU $PTY
sync
echo o > /proc/sysrq-trigger
sleep 10
