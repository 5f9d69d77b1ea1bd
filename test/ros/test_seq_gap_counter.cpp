// SeqGapCounter: gaps in header.seq are counted, a sequence that starts over or stays at 0
// (a restarted publisher, one in the same process) counts nothing.
#include <gtest/gtest.h>

#include "vegetation_nav/ros/seq_gap_counter.hpp"

using namespace vegetation_nav;

TEST(SeqGapCounter, CountsTheGaps) {
  SeqGapCounter c;
  for (uint32_t s : {7u, 8u, 9u}) c.add(s);  // a late subscriber: the first seq is not 1
  EXPECT_EQ(c.missed(), 0u);
  c.add(12);  // 10 and 11 lost
  EXPECT_EQ(c.missed(), 2u);
  c.add(13);
  c.add(20);
  EXPECT_EQ(c.missed(), 8u);
}

TEST(SeqGapCounter, RestartsAndUnsetSequencesCountNothing) {
  SeqGapCounter c;
  for (int i = 0; i < 5; ++i) c.add(0);  // seq left at 0 (same-process publisher)
  EXPECT_EQ(c.missed(), 0u);
  c.add(100);
  c.add(101);
  c.add(3);  // the publisher restarted
  c.add(4);
  EXPECT_EQ(c.missed(), 0u);
  c.restart();  // unsubscribed a while
  c.add(50);
  c.add(52);
  EXPECT_EQ(c.missed(), 1u);
}
