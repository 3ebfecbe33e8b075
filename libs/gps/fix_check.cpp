// SPDX-License-Identifier: BSD-3-Clause
// fix_check.cpp - whether the receiver's fix is good enough to start a mission (gps.h).
#include "gps.h"

namespace gps {

uint8_t mission_fix_refusals(const NmeaParser& parser, const FixRequirement& need, uint32_t now_ms) {
  auto fresh = [&](Item item) { return parser.age_ms(item, now_ms) < need.max_age_ms; };
  uint8_t refusals = 0;
  if (!is_measured_fix(parser)) refusals |= kRefuseNoFix;
  if (!fresh(kLocation)) refusals |= kRefuseStale;
  // GSA is the only sentence that says 2D or 3D. A receiver that sends none (GLL+VTG, or
  // GGA/RMC only) is taken as 3D while its fix sentences carry an altitude.
  const bool three_d = parser.valid(kFixMode) ? (fresh(kFixMode) && parser.fix_mode() == 3) : fresh(kAltitude);
  if (!three_d) refusals |= kRefuseNot3d;
  if (!fresh(kSatellites) || parser.satellites() < need.min_satellites) refusals |= kRefuseFewSatellites;
  if (!fresh(kHdop) || parser.hdop_e2() > need.max_hdop_e2) refusals |= kRefuseHighHdop;
  return refusals;
}

}  // namespace gps
