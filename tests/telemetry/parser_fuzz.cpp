// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target for telemetry::Parser (ctest: fuzz.mavlink_parser_fuzz, seeds in fuzz_corpus/).
//
// Besides the sanitizers (no crash, overflow, UB, hang) it checks each frame the parser hands out
// against the bytes actually fed, with an independent bitwise CRC: the frame must end at this
// byte, start with the STX of its version, carry a received message id and a length that message
// may have, match the reference CRC with the message's CRC_EXTRA, and its payload must be those
// bytes followed by zeros up to the message's full length. Any violation calls abort().
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "frame_builder.h"
#include "telemetry.h"

namespace {

void check(bool ok) {
  if (!ok) abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  telemetry::Parser parser;
  uint16_t handed_out = 0;
  for (size_t i = 0; i < size; ++i) {
    if (!parser.feed(data[i])) continue;
    ++handed_out;
    const telemetry::Frame& f = parser.frame();
    telemetry::MessageInfo info;
    check(telemetry::message_info(f.message_id, &info));
    check(info.received == 1);
    const bool v2 = f.version == telemetry::Version::kV2;
    const size_t header = v2 ? telemetry::kHeaderBytesV2 : telemetry::kHeaderBytesV1;
    const size_t total = header + f.length + telemetry::kChecksumBytes;
    check(i + 1 >= total);
    const uint8_t* start = data + i + 1 - total;
    check(start[0] == (v2 ? telemetry::kStxV2 : telemetry::kStxV1));
    check(start[1] == f.length);
    check(f.length <= info.full_length && f.length >= (v2 ? 1 : info.base_length));
    if (v2) check(start[2] == 0);  // neither signed nor unknown incompatibility flags
    uint16_t crc = telemetry_test::reference_crc(start + 1, header - 1 + f.length);
    crc = telemetry_test::reference_crc(&info.crc_extra, 1, crc);
    check(start[total - 2] == (uint8_t)crc && start[total - 1] == (uint8_t)(crc >> 8));
    check(memcmp(f.payload, start + header, f.length) == 0);
    for (size_t k = f.length; k < info.full_length; ++k) check(f.payload[k] == 0);
    check(f.sequence == start[v2 ? 4 : 2]);
    check(f.system_id == start[v2 ? 5 : 3]);
  }
  check(parser.stats().frames == handed_out);
  return 0;
}
