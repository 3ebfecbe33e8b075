// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "programme.h"

namespace {
using programme::Action;
using programme::Edge;
using programme::Programme;

// A fake item: runs for `length` iterations once started.
struct Runner {
  int left = 0;
  bool active() const { return left > 0; }
  void tick() {
    if (left > 0) --left;
  }
};

TEST(Programme, EachFlipStartsTheNextItemAndTheListStartsOver) {
  Programme p(3);
  Runner r;
  for (int round = 0; round < 2; ++round) {
    for (uint8_t want = 0; want < 3; ++want) {
      programme::Decision d = p.update(Edge::kOn, true, r.active());
      ASSERT_EQ(d.action, Action::kStart) << "round " << round << " item " << (int)want;
      EXPECT_EQ(d.item, want);
      r.left = 5;
      EXPECT_TRUE(p.running());
      for (int i = 0; i < 10; ++i) {
        r.tick();
        EXPECT_EQ(p.update(Edge::kNone, true, r.active()).action, Action::kNone);
      }
      EXPECT_FALSE(p.running());  // it ended on its own
      // The flip off stops what may still fly (nothing here) and counts nothing as aborted.
      EXPECT_EQ(p.update(Edge::kOff, true, r.active()).action, Action::kStop);
    }
  }
  EXPECT_EQ(p.completed(), 6);
  EXPECT_EQ(p.current(), 0);
}

TEST(Programme, FlipOffAbortsAndTheNextFlipRunsTheNextItem) {
  Programme p(3);
  Runner r;
  ASSERT_EQ(p.update(Edge::kOn, true, false).item, 0);
  r.left = 100;
  r.tick();
  ASSERT_EQ(p.update(Edge::kNone, true, r.active()).action, Action::kNone);
  programme::Decision d = p.update(Edge::kOff, true, r.active());
  EXPECT_EQ(d.action, Action::kStop);
  EXPECT_EQ(d.item, 0);  // names the item it stops
  r.left = 0;            // the caller stopped it
  EXPECT_FALSE(p.running());
  EXPECT_EQ(p.completed(), 0);  // aborted, not done
  d = p.update(Edge::kOn, true, r.active());
  EXPECT_EQ(d.action, Action::kStart);
  EXPECT_EQ(d.item, 1);
}

TEST(Programme, QuickFlicksSkipToTheWantedItemAndWrapAround) {
  Programme p(3);
  for (uint8_t want : {0, 1, 2, 0, 1}) {
    ASSERT_EQ(p.update(Edge::kOn, true, false).item, want);
    ASSERT_EQ(p.update(Edge::kOff, true, true).action, Action::kStop);
  }
  EXPECT_EQ(p.current(), 2);
}

TEST(Programme, LeavingNormalFlightAbortsAndNothingStartsUntilAllowed) {
  Programme p(2);
  ASSERT_EQ(p.update(Edge::kOn, true, false).action, Action::kStart);
  // A failsafe: the running item must stop without any switch movement.
  programme::Decision d = p.update(Edge::kNone, false, true);
  EXPECT_EQ(d.action, Action::kStop);
  // While not allowed, a flip starts nothing and is not remembered.
  EXPECT_EQ(p.update(Edge::kOn, false, false).action, Action::kStop);
  EXPECT_EQ(p.update(Edge::kNone, true, false).action, Action::kNone);
  EXPECT_EQ(p.update(Edge::kOn, true, false).item, 1);  // the list moved on
}

TEST(Programme, AnItemThatCannotStartCountsAsDone) {
  // A mission without a GPS fix: started, but not active at the next iteration.
  Programme p(2);
  ASSERT_EQ(p.update(Edge::kOn, true, false).item, 0);
  EXPECT_EQ(p.update(Edge::kNone, true, false).action, Action::kNone);
  EXPECT_FALSE(p.running());
  EXPECT_EQ(p.current(), 1);
  EXPECT_EQ(p.update(Edge::kOn, true, false).item, 1);
}

TEST(Programme, ADoneMissionIsStoppedByTheFlipOffAndNotRunAgain) {
  Programme p(2);
  ASSERT_EQ(p.update(Edge::kOn, true, false).item, 0);
  EXPECT_EQ(p.update(Edge::kNone, true, true).action, Action::kNone);   // flying the waypoints
  EXPECT_EQ(p.update(Edge::kNone, true, false).action, Action::kNone);  // last one reached: holding
  EXPECT_EQ(p.completed(), 1);
  EXPECT_EQ(p.update(Edge::kOff, true, false).action, Action::kStop);  // the hold ends
  EXPECT_EQ(p.update(Edge::kOn, true, false).item, 1);
}

TEST(Programme, FlipOnWhileRunningDoesNotRestart) {
  Programme p(2);
  ASSERT_EQ(p.update(Edge::kOn, true, false).action, Action::kStart);
  EXPECT_EQ(p.update(Edge::kOn, true, true).action, Action::kNone);
  EXPECT_EQ(p.current(), 0);
}

TEST(Programme, AnEmptyListActsAsOneItem) {
  Programme p(0);
  EXPECT_EQ(p.count(), 1);
  EXPECT_EQ(p.update(Edge::kOn, true, false).item, 0);
  EXPECT_EQ(p.update(Edge::kNone, true, false).action, Action::kNone);
  EXPECT_EQ(p.update(Edge::kOn, true, false).item, 0);
}

}  // namespace
