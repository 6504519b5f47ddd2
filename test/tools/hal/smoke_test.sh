#!/usr/bin/env bash
# Smoke tests of the HAL host tools on generated input.
#   smoke_test.sh mocap BIN_DIR   mocap_send -> file -> mocap_decode gives the CSV back
#   smoke_test.sh can   BIN_DIR   can_replay decodes a hand-written candump log
# LOCOPUSH_EMULATOR (e.g. "qemu-aarch64 -L /usr/aarch64-linux-gnu") runs cross-built tools.
set -euo pipefail
what=$1
bin=$2
run() { ${LOCOPUSH_EMULATOR:-} "$@"; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

case "$what" in
mocap)
  # Values exactly representable as floats, so the text comes back unchanged.
  cat > poses.csv <<'CSV'
sysid,compid,seq,time_usec,qw,qx,qy,qz,x,y,z
1,1,0,10000,1,0,0,0,0.5,-0.25,-0.125
1,2,0,10000,0.5,0.5,-0.5,0.5,2,1.5,-0.25
1,1,1,20000,1,0,0,0,0.5,-0.25,-0.125
1,2,1,20000,0.5,0.5,-0.5,0.5,2.0625,1.5,-0.25
1,1,2,30000,0.707106769,0,0,0.707106769,0.625,-0.25,0
CSV
  run "$bin/mocap_send" --tty frames.bin --csv poses.csv --rate 0
  # Garbage (with a false magic byte) in front, and a frame cut in half at the end.
  { printf '\x00\xfd\x13\x37'; cat frames.bin; head -c 20 frames.bin; } > capture.bin
  run "$bin/mocap_decode" capture.bin > decoded.csv 2> counters.txt
  cat counters.txt
  diff poses.csv decoded.csv
  grep -q "^accepted 5, bad crc 0" counters.txt
  echo "mocap tools: 5 poses round-tripped"
  ;;
can)
  cat > traffic.log <<'LOG'
(1700000000.000100) can0 001#8A3D777148333 8FF
(1700000000.000100) can0 001#8A3D7771483338FF
(1700000000.000200) can0 000#0270A38CC680
(1700000000.000300) can2 003#FFFFFFFFFFFFFFFC
(1700000000.000400) can1 20000040#0000000000000000
(1700000000.000500) can4 100#FF3F0000000000A0
LOG
  run "$bin/can_replay" traffic.log > decoded.csv 2> counters.txt
  cat decoded.csv counters.txt
  # The command and reply are the hand-computed frames of test_motor_codec.cpp.
  cat > expected.csv <<'CSV'
time,bus,can_id,kind,joint,p,v,kp,kd,tau
1700000000.000100,can0,001,command,0,1.000038,-2.000000,40.048840,1.000000,4.991453
1700000000.000200,can0,000,reply,1,-1.500153,2.996337,,,-7.492063
1700000000.000300,can2,003,enter_motor_mode,8,,,,,
CSV
  diff expected.csv decoded.csv
  grep -q "commands 1, replies 1, control 1, error frames 1, other 1, unparsable lines 1" counters.txt
  echo "can_replay: log decoded"
  ;;
*)
  echo "usage: smoke_test.sh mocap|can BIN_DIR" >&2
  exit 2
  ;;
esac
