// SPDX-License-Identifier: BSD-3-Clause
// wire.h - little-endian field access for the payload codecs (internal to libs/telemetry).
//
// Both the AVR and the host are little-endian with IEEE 754 floats, as MAVLink's wire format is,
// but fields sit at unaligned offsets, so every access is a memcpy.
#pragma once

#include <stdint.h>
#include <string.h>

#include "telemetry.h"

namespace telemetry {
namespace wire {

// Writes a message payload at the MAVLink 2 payload offset of a frame buffer.
struct Writer {
  explicit Writer(uint8_t* frame) : p(frame + kHeaderBytesV2) {}
  template <typename T>
  void put(T v) {
    memcpy(p, &v, sizeof(v));
    p += sizeof(v);
  }
  // A char[n] field: up to n characters, NUL-padded (so not terminated when exactly n long).
  void text(const char* s, uint8_t n, bool in_flash);
  uint8_t* p;
};

struct Reader {
  explicit Reader(const uint8_t* payload) : p(payload) {}
  template <typename T>
  T get() {
    T v;
    memcpy(&v, p, sizeof(v));
    p += sizeof(v);
    return v;
  }
  // A char[n] field into out[n + 1], NUL-terminated.
  void text(char* out, uint8_t n) {
    memcpy(out, p, n);
    out[n] = '\0';
    p += n;
  }
  const uint8_t* p;
};

// Completes the frame whose payload a Writer filled: header, truncation or MAVLink 1 layout, CRC.
// Returns the frame length.
uint8_t finish(Sender& s, uint8_t id, uint8_t* frame);

}  // namespace wire
}  // namespace telemetry
