#!/usr/bin/env bash
# Runs fault_table and checks every row against SPEC section 5's reactions and limits. The
# expectations below come from the specification (thresholds: mocap stale 50 ms and resume
# after 100 ms healthy, motor reply 2 ms, IMU stale 5 ms, contact lost 100 ms, 3 shifted
# plans), not from the program's output.
#   check_fault_table.sh [EMULATOR ARGS...] FAULT_TABLE_BINARY
set -euo pipefail
table=$("$@")
echo "$table"
fail=0
rows=0

field() {  # field ROW N: the N-th cell of a markdown row, trimmed
  echo "$1" | awk -F'|' -v n="$(($2 + 1))" '{ gsub(/^ +| +$/, "", $n); print $n }'
}
row_of() { echo "$table" | grep -F "| $1 |" | head -1 || true; }
bad() { echo "FAIL: $1: $2"; fail=1; }
# entered ROW MODE: ms after the onset at which the reaction entered MODE (empty if never)
entered() { field "$1" 4 | grep -oE "$2 @[0-9]+" | head -1 | sed 's/.*@//' || true; }

# expect NAME REACTION_REGEX MIN_MS MAX_MS [COUNTER_REGEX]
expect() {
  local name=$1 reaction=$2 lo=$3 hi=$4 counters=${5:-}
  local r
  r=$(row_of "$name")
  rows=$((rows + 1))
  if [[ -z "$r" ]]; then bad "$name" "row missing"; return; fi
  local detected react cnt valid
  detected=$(field "$r" 3); react=$(field "$r" 4); cnt=$(field "$r" 5); valid=$(field "$r" 6)
  [[ "$react" =~ $reaction ]] || bad "$name" "reaction '$react' is not /$reaction/"
  if [[ "$detected" =~ ^[0-9]+$ ]]; then
    (( detected >= lo && detected <= hi )) || bad "$name" "detected after $detected ms, not in [$lo, $hi]"
  else
    bad "$name" "not detected"
  fi
  [[ -z "$counters" || "$cnt" =~ $counters ]] || bad "$name" "counters '$cnt' lack /$counters/"
  [[ "$valid" == "yes" ]] || bad "$name" "a command sent was invalid"
  [[ "$react" != *"robot fell"* || "$reaction" == *damping* ]] || bad "$name" "the robot fell"
}
# entered_within NAME MODE MIN_MS MAX_MS: MODE was first entered MIN..MAX ms after the onset
entered_within() {
  local t
  t=$(entered "$(row_of "$1")" "$2")
  if [[ -z "$t" ]]; then
    bad "$1" "never entered $2"
  elif (( t < $3 || t > $4 )); then
    bad "$1" "$2 entered at $t ms, not in [$3, $4]"
  fi
}

# Damping: motor reply older than 2 ms (the last reply came 1 ms before the onset), motor
# error, bus-off, IMU older than 5 ms, joint limit, tilt.
# Damping lets the robot sink to the ground: "(robot fell)" is expected there.
damped='^push -> damping @[0-9]+( \(robot fell\))?$'
expect "motor reply missing > 2 ms" "$damped" 2 4 'fault motor_timeout \+1'
expect "motor error flag" "$damped" 0 2 'fault motor_fault \+1'
expect "bus-off" "$damped" 0 2 'fault bus_off \+1'
expect "IMU stall" "$damped" 4 7 'fault imu_stale \+1'
expect "joint limit" "$damped" 0 2 'fault joint_limit \+1'
# The push monitor stops the push at 10 degrees (hold: keep the balance first); the torque goes
# on and the tilt passes 30 degrees, which damps.
expect "tilt > 30 deg" '^push -> (hold @[0-9]+ -> )?damping @[0-9]+' 0 500 'fault push_unsafe \+1.*fault tilt \+1'

# Mocap stale > 50 ms -> hold; back after 100 ms of healthy data. Samples taken before the
# blackout still arrive for one latency (10 ms) and the newest may be one period (10 ms) old.
expect "mocap blackout" '^push -> hold @[0-9]+ -> (push|approach) @[0-9]+' 40 70 'fault mocap_stale \+1'
entered_within "mocap blackout" hold 40 70
entered_within "mocap blackout" "(push|approach)" 310 330  # samples arrive again at 210 ms, +100 ms
expect "corrupted mocap bytes, 150 ms" '^push -> hold @[0-9]+ -> (push|approach) @[0-9]+' 0 1 \
  'mavlink bad_crc \+[0-9]+.*corrupted poses accepted 0$'
# On the wire the onset is at once: the newest clean frame arrived up to 10 ms before it.
entered_within "corrupted mocap bytes, 150 ms" hold 40 60
entered_within "corrupted mocap bytes, 150 ms" "(push|approach)" 250 270  # clean from 150 ms, +100 ms

# Short corruption (< 50 ms) and single NaN samples: rejected and counted, no mode change.
for kind in "bit flips" "dropped bytes" "inserted bytes" "garbage" "truncated frames" "bad CRC" "wrong sequence"; do
  expect "corrupted mocap bytes, 30 ms: $kind" '^push$' 0 11 'mavlink .*corrupted poses accepted 0$'
done
expect "NaN in an IMU sample" '^push$' 0 2 'imu_rejected \+1'
expect "NaN in a mocap sample (bytes)" '^push$' 0 11 'mavlink non_finite \+1'
expect "NaN in a mocap sample (pose)" '^push$' 0 11 'mocap_rejected \+1'
expect "NaN in a motor reply" '^push$' 0 2 'motor_states_rejected \+1'

# Contact lost -> hold, then re-approach. The box moved 0.3 m at once: the box estimator sees the
# jump at the next mocap sample (10 ms apart, 10 ms late) and the push monitor stops the push
# then, before the head has been off the face for the geometric 100 ms.
expect "contact with the box lost" '^push -> hold @[0-9]+ -> approach @[0-9]+' 0 30 'fault contact_lost \+1'
# Solver not converged: the previous plan shifted at most 3 times, then hold. The MPC solves
# every 3 ms, so the first failure comes within 3 ms and the 4th three periods later.
expect "solver not converged" '^push -> hold @[0-9]+' 0 3 'plan_fallbacks \+3'
entered_within "solver not converged" hold 9 13
# Repeated overruns -> hold.
expect "repeated overruns" '^push -> hold @[0-9]+' 0 10 'fault overruns \+1'
# The same from a row that runs after the safety row (it is seen in the next tick's).
expect "overruns after the safety row" '^push -> hold @[0-9]+' 0 10 'fault overruns \+1'

count=$(echo "$table" | grep '^| ' | grep -vc -e '^| fault |' -e '^|---' || true)
echo "checked $rows rows; the table has $count"
(( count == rows )) || bad "table" "$count rows printed, $rows expected"
exit $fail
