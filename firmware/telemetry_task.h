// SPDX-License-Identifier: BSD-3-Clause
// telemetry_task.h - MAVLink on USART1 (the XBee): HEARTBEAT, ATTITUDE and SYS_STATUS streams at
// rates planned from the link's baud, and the receive side (frames counted, the protocol version
// followed). The decisions live in libs/telemetry; this file only wires them to the craft.
#pragma once

#include "telemetry.h"

namespace telemetry_task {

void open_port();  // with the other UARTs, before interrupts are enabled
void init();       // plans the streams; says on the console if the link is too slow for them
void run();        // every loop iteration: receive a bounded slice, send at most one frame

struct Counters {
  telemetry::TxStats tx;
  telemetry::ParserStats rx;
  uint16_t deferred;  // iterations a due stream waited for room in the ring
};
Counters counters();

}  // namespace telemetry_task
