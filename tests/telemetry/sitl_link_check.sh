#!/bin/sh
# The firmware image in quad-sitl with USART1 on UDP (--udp), and node-mavlink as the ground
# station (node/sitl_link.js): HEARTBEAT, ATTITUDE and SYS_STATUS must arrive with good CRCs.
#   sitl_link_check.sh QUAD_SITL ELF SCENARIO NODE
# Exit 77 (skipped) without node-mavlink.
set -u
sitl="$1" elf="$2" scenario="$3" node="$4"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node/node_modules/node-mavlink" ]; then
  echo "SKIP: node-mavlink is not installed in tests/telemetry/node (tools/install-deps)"
  exit 77
fi
port=$((20000 + $$ % 20000))
"$sitl" --elf "$elf" --quiet --udp "$port" --duration 30 "$scenario" >/dev/null 2>&1 &
sim=$!
"$node" "$here/node/sitl_link.js" "$port" 4
rc=$?
kill "$sim" 2>/dev/null
wait "$sim" 2>/dev/null
exit $rc
