// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "orientation.h"

namespace {

TEST(Orientation, DefaultMountingIsAHalfTurnAboutX) {
  quad::Vec3f b = imu::to_body(imu::kGy80ArrowForwardComponentsUp, {1.0f, 2.0f, 3.0f});
  EXPECT_EQ(b.x, 1.0f);
  EXPECT_EQ(b.y, -2.0f);
  EXPECT_EQ(b.z, -3.0f);
}

TEST(Orientation, MultiWiiMountingSwapsXAndY) {
  quad::Vec3f b = imu::to_body(imu::kGy80YForwardComponentsUp, {1.0f, 2.0f, 3.0f});
  EXPECT_EQ(b.x, 2.0f);
  EXPECT_EQ(b.y, 1.0f);
  EXPECT_EQ(b.z, -3.0f);
}

TEST(Orientation, ToChipInvertsToBody) {
  imu::Orientation odd = {{-3, 1, -2}};
  ASSERT_TRUE(imu::valid(odd));
  quad::Vec3f v = {0.25f, -4.0f, 7.5f};
  quad::Vec3f back = imu::to_chip(odd, imu::to_body(odd, v));
  EXPECT_EQ(back.x, v.x);
  EXPECT_EQ(back.y, v.y);
  EXPECT_EQ(back.z, v.z);
  quad::Vec3f b = imu::to_body(odd, v);  // body x = -chip z, y = chip x, z = -chip y
  EXPECT_EQ(b.x, -7.5f);
  EXPECT_EQ(b.y, 0.25f);
  EXPECT_EQ(b.z, 4.0f);
}

TEST(Orientation, OnlySignedPermutationsAreValid) {
  EXPECT_TRUE(imu::valid(imu::kGy80ArrowForwardComponentsUp));
  EXPECT_FALSE(imu::valid(imu::Orientation{{1, 1, 3}}));
  EXPECT_FALSE(imu::valid(imu::Orientation{{0, 2, 3}}));
  EXPECT_FALSE(imu::valid(imu::Orientation{{1, 2, 4}}));
}

}  // namespace
