// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "fake_hal.h"
#include "hal/esc_pwm.h"
#include "pwm_math.h"

namespace {

TEST(PwmMath, FrameTopForTheSupportedRates) {
  EXPECT_EQ(hal::detail::frame_top(50), 39999);  // 20 ms
  EXPECT_EQ(hal::detail::frame_top(400), 4999);  // 2.5 ms
  EXPECT_EQ(hal::detail::frame_top(490), 4080);  // 2.0405 ms, still > 2000 us
}

TEST(PwmMath, PulseClampsAndCompareValue) {
  EXPECT_EQ(hal::detail::clamp_pulse_ticks(0), 2000);
  EXPECT_EQ(hal::detail::clamp_pulse_ticks(3001), 3001);  // 1500.5 us: half-us resolution kept
  EXPECT_EQ(hal::detail::clamp_pulse_ticks(60000), 4000);
  EXPECT_EQ(hal::detail::pulse_to_ocr(3000), 2999);  // high for OCR + 1 ticks
}

TEST(PwmMath, FrameRateRange) {
  EXPECT_FALSE(hal::detail::frame_hz_valid(49));
  EXPECT_TRUE(hal::detail::frame_hz_valid(50));
  EXPECT_TRUE(hal::detail::frame_hz_valid(490));
  EXPECT_FALSE(hal::detail::frame_hz_valid(491));
}

class EscTest : public ::testing::Test {
 protected:
  void SetUp() override { hal::fake::reset(); }
};

TEST_F(EscTest, InitStartsEveryMotorAtTheMinimumPulse) {
  ASSERT_TRUE(hal::esc::init(400));
  EXPECT_EQ(hal::esc::frame_hz(), 400);
  for (uint8_t i = 0; i < hal::esc::kOutputCount; ++i) EXPECT_EQ(hal::esc::pulse_ticks(i), 2000);
}

TEST_F(EscTest, OutOfRangeFrameRateStartsNothing) {
  EXPECT_FALSE(hal::esc::init(1000));
  uint16_t us[4] = {1500, 1500, 1500, 1500};
  hal::esc::write_us(us);
  EXPECT_EQ(hal::esc::pulse_ticks(0), 0);  // no output was ever enabled
}

TEST_F(EscTest, WritesAreClampedToTheEscRange) {
  ASSERT_TRUE(hal::esc::init(50));
  uint16_t us[4] = {900, 1000, 1500, 2600};
  hal::esc::write_us(us);
  EXPECT_EQ(hal::esc::pulse_ticks(0), 2000);
  EXPECT_EQ(hal::esc::pulse_ticks(1), 2000);
  EXPECT_EQ(hal::esc::pulse_ticks(2), 3000);
  EXPECT_EQ(hal::esc::pulse_ticks(3), 4000);
  uint16_t ticks[4] = {2001, 2999, 3333, 3999};
  hal::esc::write_ticks(ticks);
  EXPECT_EQ(hal::esc::pulse_ticks(2), 3333);
  EXPECT_EQ(hal::esc::pulse_ticks(7), 0);  // no such channel
}

}  // namespace
