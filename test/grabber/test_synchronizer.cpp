// Timestamp pairing of the ToF and colour streams.
#include <gtest/gtest.h>

#include <tricam/devices/synchronizer.h>

namespace {

using tricam::MatchedSet;
using tricam::StreamFrame;
using tricam::Synchronizer;

StreamFrame frame(int stream, double t, std::uint64_t seq = 0) {
  StreamFrame f;
  f.stream = stream;
  f.timestamp = t;
  f.sequence = seq;
  return f;
}

TEST(Synchronizer, PairsEachTofFrameWithTheNearestColourFramesInOrder) {
  Synchronizer s(2, 0.010);
  std::vector<MatchedSet> out;
  for (int k = 0; k < 5; ++k) {
    const double t = k / 30.0;
    s.push(frame(0, t, k), 0, out);
    s.push(frame(1, t + 0.003, k), 0, out);  // left 3 ms late
    s.push(frame(2, t - 0.002, k), 0, out);  // right 2 ms early
  }
  s.push(frame(2, 5 / 30.0, 5), 0, out);  // lets the last set complete (a right frame past it)
  ASSERT_EQ(out.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(out[k].tof.sequence, static_cast<std::uint64_t>(k));
    EXPECT_EQ(out[k].images[0].sequence, static_cast<std::uint64_t>(k));
    EXPECT_EQ(out[k].images[1].sequence, static_cast<std::uint64_t>(k));
  }
  EXPECT_EQ(s.dropped()[0], 0u);
}

TEST(Synchronizer, UnpairedTofFrameIsDroppedAndCounted) {
  Synchronizer s(1, 0.005);
  std::vector<MatchedSet> out;
  s.push(frame(0, 0.0, 0), 0, out);
  s.push(frame(1, 0.020, 0), 0, out);  // the colour stream moved past t = 0 without a frame near it
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(s.dropped()[0], 1u);
  s.push(frame(0, 0.021, 1), 0, out);
  EXPECT_TRUE(out.empty()) << "a nearer colour frame may still come";
  s.push(frame(1, 0.054, 1), 0, out);  // it did not: the one at 0.020 is the match
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].tof.sequence, 1u);
  EXPECT_EQ(out[0].images[0].timestamp, 0.020);
}

TEST(Synchronizer, LateColourFramesAreDroppedAndCounted) {
  Synchronizer s(1, 0.005);
  std::vector<MatchedSet> out;
  s.push(frame(1, 0.0, 0), 0, out);
  s.push(frame(1, 0.1, 1), 0, out);
  s.push(frame(0, 0.1, 0), 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].images[0].sequence, 1u);
  EXPECT_EQ(s.dropped()[1], 1u);  // the frame at t = 0 never matched
  s.push(frame(1, 0.05, 2), 0, out);  // back in time: late
  EXPECT_EQ(s.dropped()[1], 2u);
}

TEST(Synchronizer, ADeadStreamIsNotWaitedFor) {
  Synchronizer s(2, 0.005);
  std::vector<MatchedSet> out;
  s.push(frame(0, 1.0, 0), 0, out);
  s.push(frame(1, 1.0, 0), 0, out);
  EXPECT_TRUE(out.empty());  // waiting for the right camera
  s.markDead(2, 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].images[0].timestamp == 1.0);
  EXPECT_FALSE(out[0].images[1].image);  // no frame for the dead camera
  s.push(frame(0, 2.0, 1), 0, out);
  s.push(frame(1, 2.0, 1), 0, out);
  EXPECT_EQ(out.size(), 2u);
}

TEST(Synchronizer, PendingTofFramesAreBounded) {
  Synchronizer s(1, 0.005, 4);
  std::vector<MatchedSet> out;
  for (int k = 0; k < 10; ++k) s.push(frame(0, k * 0.1, k), 0, out);  // the colour camera never delivers
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(s.dropped()[0], 6u);
  EXPECT_EQ(s.received()[0], 10u);
}

TEST(Synchronizer, RepeatedAndLateTimestampsAreDroppedALargeStepBackRestartsTheClock) {
  using A = Synchronizer::Arrival;
  Synchronizer s(1, 0.005);
  std::vector<MatchedSet> out;
  EXPECT_EQ(s.push(frame(0, 10.0, 0), 0, out), A::kAccepted);
  EXPECT_EQ(s.push(frame(0, 10.0, 1), 0, out), A::kRepeated);
  EXPECT_EQ(s.push(frame(0, 9.5, 2), 0, out), A::kLate);
  EXPECT_EQ(s.last(0), 10.0);
  EXPECT_EQ(s.dropped()[0], 2u);
  EXPECT_EQ(s.push(frame(1, 10.0, 0), 0, out), A::kAccepted);
  ASSERT_EQ(out.size(), 1u);
  // Both clocks start over: the frames after the step pair again.
  EXPECT_EQ(s.push(frame(0, 2.0, 3), 0, out), A::kRestarted);
  EXPECT_EQ(s.last(0), 2.0);
  EXPECT_EQ(s.push(frame(1, 2.001, 1), 0, out), A::kRestarted);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].tof.sequence, 3u);
  EXPECT_EQ(out[1].images[0].sequence, 1u);
}

}  // namespace
