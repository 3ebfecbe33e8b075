// SPDX-License-Identifier: BSD-3-Clause
// frame_recorder.h - the encoder side of the node-mavlink cross-checks (crosscheck.cpp,
// tests/tools/link/ground_crosscheck.cpp): frames encoded one after the other into one byte
// stream, each with what it was given, as JSON for the .js half to compare field by field.
#pragma once

#include <stdint.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "telemetry.h"

namespace telemetry_test {

struct FrameRecorder {
  std::vector<uint8_t> bytes;
  nlohmann::json frames = nlohmann::json::array();
  telemetry::Sender sender;

  template <typename M>
  void add(const char* name, const M& m, const nlohmann::json& fields) {
    uint8_t f[telemetry::kMaxFrameBytes];
    const uint8_t seq = sender.sequence;
    const uint8_t n = encode(sender, m, f);
    bytes.insert(bytes.end(), f, f + n);
    frames.push_back({{"name", name},
                      {"version", sender.version == telemetry::Version::kV2 ? 2 : 1},
                      {"seq", seq},
                      {"sysid", sender.system_id},
                      {"compid", sender.component_id},
                      {"length", n},
                      {"fields", fields}});
  }
};

}  // namespace telemetry_test
