// Loss seen by a receiver: gaps in the utime of periodic channels.
#include "hmcl/core/bus.hpp"
#include "hmcl/core/gaps.hpp"

#include <hmcl/ins_t.hpp>
#include <hmcl/planar_lidar_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

namespace {

TEST(GapCounter, CountsNothingOnAnUnbrokenStream) {
  hmcl::GapCounter counter;
  for (int i = 0; i < 200; ++i) counter.add(1'000'000 + i * 10'000);
  EXPECT_EQ(counter.messages(), 200);
  EXPECT_EQ(counter.gaps(), 0);
  EXPECT_EQ(counter.missing(), 0);
  EXPECT_DOUBLE_EQ(counter.periodUs(), 10'000.0);
}

TEST(GapCounter, CountsHolesAndTheMessagesTheyStandFor) {
  hmcl::GapCounter counter;
  // 100 Hz with message 20 lost and messages 50..52 lost.
  for (int i = 0; i < 100; ++i) {
    if (i == 20 || (i >= 50 && i <= 52)) continue;
    counter.add(i * 10'000);
  }
  EXPECT_EQ(counter.messages(), 96);
  EXPECT_EQ(counter.gaps(), 2);
  EXPECT_EQ(counter.missing(), 4);
  EXPECT_EQ(counter.outOfOrder(), 0);
}

TEST(GapCounter, AddReportsAHoleOnceTheNextMessageConfirmsIt) {
  hmcl::GapCounter counter;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(counter.add(i * 10'000), 0);
  EXPECT_EQ(counter.add(13 * 10'000), 0);  // a hole, or a new rate: the next message tells
  EXPECT_EQ(counter.add(14 * 10'000), 3);
  EXPECT_EQ(counter.confirmedHoleUtime(), 13 * 10'000);
  EXPECT_EQ(counter.add(15 * 10'000), 0);
}

TEST(GapCounter, ARateChangeIsNoLoss) {
  hmcl::GapCounter counter;
  int64_t t = 0;
  for (int i = 0; i < 50; ++i) counter.add(t += 10'000);  // 100 Hz
  for (int i = 0; i < 50; ++i) counter.add(t += 20'000);  // then 50 Hz
  for (int i = 0; i < 50; ++i) counter.add(t += 5'000);   // then 200 Hz
  for (int i = 0; i < 50; ++i) counter.add(t += 30'000);  // then 33 Hz
  EXPECT_EQ(counter.gaps(), 0);
  EXPECT_EQ(counter.missing(), 0);
  // And the new rate is learnt: a hole in it counts again.
  counter.add(t += 60'000);
  counter.add(t += 30'000);
  EXPECT_EQ(counter.missing(), 1);
}

TEST(GapCounter, AnEventDrivenChannelIsNoLoss) {
  // Irregular intervals (a scanner that logs on motion: 0.55 to 4 times the usual interval) and a
  // long pause: timing, not loss.
  std::mt19937 rng(3);
  std::discrete_distribution<int> kind({70, 20, 7, 3});
  const double factor[] = {1.0, 0.55, 2.0, 3.9};
  hmcl::GapCounter counter;
  int64_t t = 0;
  for (int i = 0; i < 500; ++i) {
    counter.add(t += static_cast<int64_t>(240'000 * factor[kind(rng)]));
    if (i == 250) t += 30'000'000;  // stopped for 30 s
  }
  EXPECT_EQ(counter.missing(), 0);
  EXPECT_EQ(counter.gaps(), 0);
  EXPECT_EQ(counter.pauses(), 1);
}

TEST(GapCounter, ToleratesJitterAndEstimatesRandomLoss) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> jitter(-1500, 1500);  // ±15 % of the period
  std::bernoulli_distribution lost(0.1);
  hmcl::GapCounter counter;
  int dropped = 0;
  for (int i = 0; i < 2000; ++i) {
    if (i > 10 && lost(rng)) {
      ++dropped;
      continue;
    }
    counter.add(i * 10'000 + jitter(rng));
  }
  EXPECT_NEAR(counter.periodUs(), 10'000.0, 300.0);
  // Only the rare double drop with extreme jitter can be miscounted.
  EXPECT_NEAR(static_cast<double>(counter.missing()), dropped, 0.02 * dropped);
  EXPECT_GT(dropped, 150);
}

TEST(GapCounter, CountsReorderedMessagesSeparately) {
  hmcl::GapCounter counter;
  for (int i = 0; i < 10; ++i) counter.add(i * 100'000);
  counter.add(850'000);  // older than the last one
  counter.add(900'000);  // repeated
  counter.add(1'000'000);
  EXPECT_EQ(counter.outOfOrder(), 2);
  EXPECT_EQ(counter.gaps(), 0);
}

TEST(GapCounter, FormatsOnlyChannelsWithProblems) {
  std::map<std::string, hmcl::GapCounter> counters;
  for (int i = 0; i < 20; ++i) counters["IMU"].add(i * 10'000);
  EXPECT_EQ(hmcl::formatGaps(counters), "none");
  for (int i = 0; i < 20; ++i)
    if (i != 10) counters["SCAN"].add(i * 100'000);
  counters["SCAN"].add(1'000);
  EXPECT_EQ(hmcl::formatGaps(counters), "SCAN 1 (~1 lost, 1 out of order)");
}

template <class Msg>
void deliver(hmcl::Bus& bus, const std::string& channel, const Msg& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bus.dispatch(channel, bytes.data(), static_cast<int>(bytes.size()));
}

TEST(BusGaps, CountsEachSubscribedChannelOnce) {
  hmcl::Bus bus;
  int scans = 0, imus = 0;
  bus.subscribe<hmcl::planar_lidar_t>("SCAN", [&](const hmcl::planar_lidar_t&) { ++scans; });
  bus.subscribe<hmcl::planar_lidar_t>("SCAN", [&](const hmcl::planar_lidar_t&) { ++scans; });
  bus.subscribe<hmcl::ins_t>("IMU", [&](const hmcl::ins_t&) { ++imus; });
  ::testing::internal::CaptureStderr();
  for (int i = 0; i < 30; ++i) {
    hmcl::ins_t imu{};
    imu.utime = i * 10'000;
    deliver(bus, "IMU", imu);
    if (i % 10 == 7) continue;  // lose every 10th scan-sized slot
    hmcl::planar_lidar_t scan{};
    scan.utime = i * 100'000;
    deliver(bus, "SCAN", scan);
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(imus, 30);
  EXPECT_EQ(scans, 2 * 27);
  // The first hole is reported as it happens; later ones within 5 s are only counted.
  EXPECT_THAT(err, ::testing::HasSubstr("message loss: ~1 missing on SCAN before utime 800000 (1 so far)"));
  ASSERT_EQ(bus.gapCounters().size(), 2u);
  EXPECT_EQ(bus.gapCounters().at("SCAN").messages(), 27);
  EXPECT_EQ(bus.gapCounters().at("SCAN").missing(), 3);
  EXPECT_EQ(bus.gapCounters().at("IMU").missing(), 0);
}

TEST(GapCounter, AbsurdStampsAreOutOfOrderNotYearsOfLoss) {
  hmcl::GapCounter counter;
  for (int i = 0; i < 50; ++i) counter.add(1'000'000 + i * 10'000);
  counter.add(INT64_MAX);  // would overflow the interval and stall the counter
  counter.add(INT64_MIN);
  for (int i = 50; i < 100; ++i) counter.add(1'000'000 + i * 10'000);
  EXPECT_EQ(counter.gaps(), 0);
  EXPECT_EQ(counter.missing(), 0);
  EXPECT_EQ(counter.outOfOrder(), 2);
}

}  // namespace
