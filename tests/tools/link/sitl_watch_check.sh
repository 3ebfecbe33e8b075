#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# quad-link against the firmware image in quad-sitl (USART1 on UDP, --udp):
#  1. `quad-link watch --once` straight on quad-sitl's port: HEARTBEAT, ATTITUDE and SYS_STATUS
#     decoded (craft, attitude and battery lines), no bad CRC, no sequence gap;
#  2. the bridge on quad-sitl's port with `quad-link watch --listen` behind it, as QGroundControl
#     would sit: the craft is seen armed in the pilot's mode once the scenario arms it, nothing
#     lost or corrupted either way.
#   sitl_watch_check.sh QUAD_SITL QUAD_LINK ELF SCENARIO
set -u
sitl="$1" link="$2" elf="$3" scenario="$4"
if [ ! -f "$elf" ]; then
  echo "FAIL: no AVR image at $elf (cmake --preset avr && cmake --build --preset avr)"
  exit 1
fi
port=$((20000 + $$ % 20000))
gcs=$((port + 1))
out="${TMPDIR:-/tmp}/quad_link_sitl.$$"
fail=0
check() {  # check FILE PATTERN WHAT
  if ! grep -q -- "$2" "$1"; then
    echo "FAIL: $3: no '$2' in:"
    cat "$1"
    fail=1
  fi
}
"$sitl" --elf "$elf" --quiet --udp "$port" --duration 60 "$scenario" >/dev/null 2>&1 &
sim=$!
"$link" watch --once --wait 20 --udp "127.0.0.1:$port" >"$out.once" 2>&1
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: watch --once exit $rc"; fail=1; }
check "$out.once" "^craft     system 1 component 1, " "watch --once"
check "$out.once" "^attitude  roll " "watch --once"
check "$out.once" "^battery   1[0-9]\.[0-9][0-9] V" "watch --once"
check "$out.once" " 0 bad CRC, 0 lost " "watch --once"
cat "$out.once"

"$link" --udp "127.0.0.1:$port" --gcs "127.0.0.1:$gcs" --duration 12 --stats 0 >"$out.bridge" 2>&1 &
bridge=$!
"$link" watch --count 8 --interval 1 --wait 10 --listen "$gcs" >"$out.watch" 2>&1
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: watch --listen behind the bridge exit $rc"; fail=1; }
wait "$bridge"
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: the bridge exit $rc"; fail=1; }
check "$out.watch" "ARMED, mode pilot, ACTIVE" "watch behind the bridge"
check "$out.watch" " 0 bad CRC, 0 lost " "watch behind the bridge"
check "$out.bridge" "^from the craft: [0-9]* bytes, [1-9][0-9]* frames, 0 bad CRC, 0 lost" "the bridge"
check "$out.bridge" "^to the craft:   [0-9]* bytes, [1-9][0-9]* frames, 0 bad CRC" "the bridge"
tail -8 "$out.watch"
cat "$out.bridge"
kill "$sim" 2>/dev/null
wait "$sim" 2>/dev/null
rm -f "$out.once" "$out.watch" "$out.bridge"
exit $fail
