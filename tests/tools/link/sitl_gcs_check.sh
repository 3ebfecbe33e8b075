#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# quad-link as the ground station of the firmware image in quad-sitl (USART1 on UDP): the
# parameter list, a rate gain set in flight and read back, an out-of-range value refused with the
# craft's reason, a disarm in flight refused. Needs an image that answers the parameter and
# command protocols (branch mavfw; not registered in ctest before that is merged).
#   sitl_gcs_check.sh QUAD_SITL QUAD_LINK ELF SCENARIO
set -u
sitl="$1" link="$2" elf="$3" scenario="$4"
[ -f "$elf" ] || { echo "FAIL: no AVR image at $elf"; exit 1; }
port=$((20000 + $$ % 20000))
at="--udp 127.0.0.1:$port"
out="${TMPDIR:-/tmp}/quad_link_gcs.$$"
fail=0
expect() {  # expect WANT_RC GOT_RC PATTERN FILE WHAT
  if [ "$2" -ne "$1" ] || ! grep -q -- "$3" "$4"; then
    echo "FAIL: $5: exit $2 (want $1), no '$3' in:"
    cat "$4"
    fail=1
  fi
}
"$sitl" --elf "$elf" --quiet --udp "$port" --duration 120 "$scenario" >/dev/null 2>&1 &
sim=$!
"$link" params $at --wait 20 >"$out" 2>&1
expect 0 $? "^RAT_RLL_P " "$out" "params (the list)"
[ "$(wc -l <"$out")" -ge 10 ] || { echo "FAIL: fewer than 10 parameters"; cat "$out"; fail=1; }
armed=0
for i in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do
  "$link" watch --once $at >"$out" 2>&1
  if grep -q "ARMED, mode pilot" "$out"; then armed=1; break; fi
  sleep 0.5
done
[ $armed -eq 1 ] || { echo "FAIL: never saw the craft armed"; cat "$out"; fail=1; }
"$link" params --set RAT_RLL_P=0.25 --get RAT_RLL_P $at >"$out" 2>&1
expect 0 $? "^RAT_RLL_P        0.25$" "$out" "a rate gain set in flight"
"$link" params --set RAT_RLL_P=1000 $at >"$out" 2>&1
expect 3 $? "craft: WARNING: PARAM RAT_RLL_P: out-of-range" "$out" "an out-of-range gain"
"$link" disarm $at >"$out" 2>&1
expect 3 $? "disarm: MAV_RESULT_DENIED" "$out" "a disarm in flight"
kill "$sim" 2>/dev/null
wait "$sim" 2>/dev/null
rm -f "$out"
exit $fail
