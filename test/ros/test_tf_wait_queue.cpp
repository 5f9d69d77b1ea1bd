// The ordered, non-blocking tf wait queue on a plain tf2::BufferCore (no master): in-order
// release, tf arriving late, the timeout drop, tf that never arrives, time going backwards,
// the end-of-line stamp, overflow and tf1-style frame ids.
#include <gtest/gtest.h>
#include <tf2/buffer_core.h>

#include <string>
#include <vector>

#include "vegetation_nav/ros/tf_wait_queue.hpp"

using namespace vegetation_nav;

namespace {

void addTf(tf2::BufferCore* tf, double t, const std::string& child = "laser") {
  geometry_msgs::TransformStamped m;
  m.header.stamp = ros::Time(t);
  m.header.frame_id = "odom";
  m.child_frame_id = child;
  m.transform.rotation.w = 1.0;
  m.transform.translation.x = t;
  tf->setTransform(m, "test");
}

struct Fixture {
  tf2::BufferCore tf{ros::Duration(10.0)};
  TfWaitQueueConfig config;
  std::vector<int> released;
  std::vector<bool> end_covered;
  Fixture() { config.wait_s = 0.5; }
  template <class Q>
  std::size_t drain(Q& q, bool final = false) {
    return q.drain(
        [this](int id, const std::string& frame, const ros::Time&, bool end) {
          EXPECT_EQ(frame, "laser");
          released.push_back(id);
          end_covered.push_back(end);
        },
        final);
  }
};

}  // namespace

TEST(TfWaitQueue, ReleasesInOrderAsTfCoversThem) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  addTf(&f.tf, 0.0);
  addTf(&f.tf, 1.25);
  for (int k = 1; k <= 3; ++k) q.push(k, "laser", ros::Time(0.5 * k));  // 0.5, 1.0, 1.5
  EXPECT_EQ(f.drain(q), 2u);
  EXPECT_EQ(f.released, (std::vector<int>{1, 2}));
  EXPECT_EQ(q.size(), 1u);  // 1.5 s is beyond tf: it waits, not dropped
  addTf(&f.tf, 2.0);
  f.drain(q);
  EXPECT_EQ(f.released, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(q.stats().released, 3u);
  EXPECT_EQ(q.stats().dropped(), 0u);
}

TEST(TfWaitQueue, TfArrivingLateStillReleasesEverythingInOrder) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  q.push(1, "laser", ros::Time(1.0));
  q.push(2, "laser", ros::Time(1.2));
  EXPECT_EQ(f.drain(q), 0u);  // nothing known yet, nothing expired
  addTf(&f.tf, 0.9);
  addTf(&f.tf, 1.3);
  EXPECT_EQ(f.drain(q), 2u);
  EXPECT_EQ(f.released, (std::vector<int>{1, 2}));
}

TEST(TfWaitQueue, DropsAfterWaitOfNewerMessageTimeAndCounts) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  addTf(&f.tf, 0.0);
  addTf(&f.tf, 0.5);
  q.push(1, "laser", ros::Time(1.0));  // tf ends at 0.5: never covered
  q.push(2, "laser", ros::Time(1.4));  // 0.4 s newer: 1 still waits
  f.drain(q);
  EXPECT_EQ(q.stats().dropped_timeout, 0u);
  q.push(3, "laser", ros::Time(1.6));  // 0.6 s newer than 1: it expires
  f.drain(q);
  EXPECT_EQ(q.stats().dropped_timeout, 1u);
  EXPECT_TRUE(f.released.empty());
  EXPECT_NE(q.lastError().find("odom <- laser"), std::string::npos) << q.lastError();
  // tf comes for the others: they are released, in order.
  addTf(&f.tf, 2.0);
  f.drain(q);
  EXPECT_EQ(f.released, (std::vector<int>{2, 3}));
}

TEST(TfWaitQueue, UnknownFrameNeverArrivesIsDroppedNotStuck) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  addTf(&f.tf, 0.0);
  addTf(&f.tf, 10.0);
  q.push(1, "nowhere", ros::Time(1.0));
  q.push(2, "laser", ros::Time(1.1));
  f.drain(q);
  EXPECT_TRUE(f.released.empty());  // 2 waits behind 1: order is kept
  q.push(3, "laser", ros::Time(2.0));
  f.drain(q);
  EXPECT_EQ(q.stats().dropped_timeout, 1u);
  EXPECT_EQ(f.released, (std::vector<int>{2, 3}));
  // At the end of a bag everything left is decided: released if possible, else dropped.
  q.push(4, "nowhere", ros::Time(2.1));
  q.push(5, "laser", ros::Time(2.2));
  f.drain(q, /*final=*/true);
  EXPECT_EQ(q.stats().dropped_timeout, 2u);
  EXPECT_EQ(f.released.back(), 5);
  EXPECT_EQ(q.size(), 0u);
}

TEST(TfWaitQueue, TimeGoingBackwardsClearsTheQueue) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  q.push(1, "laser", ros::Time(5.0));
  q.push(2, "laser", ros::Time(5.1));
  EXPECT_EQ(q.push(3, "laser", ros::Time(1.0)), TfWaitQueue<int>::Push::TimeJump);
  EXPECT_EQ(q.stats().time_jumps, 1u);
  EXPECT_EQ(q.stats().dropped_time_jump, 2u);
  EXPECT_EQ(q.size(), 1u);
  addTf(&f.tf, 0.5);
  addTf(&f.tf, 1.5);
  f.drain(q);
  EXPECT_EQ(f.released, (std::vector<int>{3}));
}

TEST(TfWaitQueue, EndStampWaitsThenReleasesPartialWhenExpired) {
  Fixture f;
  TfWaitQueue<int> q(&f.tf, f.config);
  addTf(&f.tf, 0.0);
  addTf(&f.tf, 1.0);
  q.push(1, "laser", ros::Time(0.9), ros::Time(1.05));  // end beyond tf
  f.drain(q);
  EXPECT_TRUE(f.released.empty());
  addTf(&f.tf, 1.1);
  f.drain(q);
  ASSERT_EQ(f.released.size(), 1u);
  EXPECT_TRUE(f.end_covered[0]);
  q.push(2, "laser", ros::Time(1.05), ros::Time(1.2));  // end never covered
  q.push(3, "laser", ros::Time(1.7));
  f.drain(q);
  ASSERT_EQ(f.released.size(), 2u);
  EXPECT_FALSE(f.end_covered[1]);
  EXPECT_EQ(q.stats().released_partial, 1u);
}

TEST(TfWaitQueue, OverflowDropsOldestAndSlashFramesWork) {
  Fixture f;
  f.config.max_size = 2;
  TfWaitQueue<int> q(&f.tf, f.config);
  for (int k = 1; k <= 4; ++k) q.push(k, "/laser", ros::Time(1.0 + 0.01 * k));
  EXPECT_EQ(q.stats().dropped_overflow, 2u);
  EXPECT_EQ(q.push(9, "", ros::Time(1.1)), TfWaitQueue<int>::Push::NoFrame);
  EXPECT_EQ(q.stats().dropped_no_frame, 1u);
  addTf(&f.tf, 0.0);
  addTf(&f.tf, 2.0);
  f.drain(q);
  EXPECT_EQ(f.released, (std::vector<int>{3, 4}));
}
