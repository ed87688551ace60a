#include "hmcl/core/lcm_log.hpp"
#include "hmcl/core/recorder.hpp"

#include <gtest/gtest.h>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

namespace fs = std::filesystem;

namespace {

void countMessage(const lcm_recv_buf_t*, const char*, void* count) { ++*static_cast<int64_t*>(count); }

// Publishes a burst before anyone handles: what a recorder gets when it is descheduled while the
// bus goes on.
void publishBurst(lcm::LCM& lcm) {
  for (int32_t i = 0; i < 3000; ++i) lcm.publish("ODOMETRY", &i, sizeof i);
  for (int32_t i = 0; i < 300; ++i) lcm.publish("POSE_ESTIMATE", &i, sizeof i);
  for (int32_t i = 0; i < 50; ++i) lcm.publish("NOT_RECORDED", &i, sizeof i);
}

}  // namespace

TEST(Recorder, WritesEveryMessageInOrderWithItsChannel) {
  const fs::path path = fs::temp_directory_path() / ("hmcl_recorder_" + std::to_string(::getpid()) + ".lcmlog");
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  {
    hmcl::Recorder recorder(lcm, "ODOMETRY|POSE_ESTIMATE", path.string());
    publishBurst(lcm);
    while (lcm.handleTimeout(0) > 0) {
    }
    EXPECT_EQ(recorder.messages(), 3300);
    EXPECT_EQ(recorder.counts().at("ODOMETRY"), 3000);
    EXPECT_EQ(recorder.counts().at("POSE_ESTIMATE"), 300);
    EXPECT_EQ(recorder.counts().count("NOT_RECORDED"), 0u);
    EXPECT_EQ(recorder.bytes(), 3300 * 4);
    EXPECT_NE(recorder.summary().find("3300 messages"), std::string::npos) << recorder.summary();
  }
  // The log holds every message in publishing order.
  hmcl::LogReader reader(path.string());
  int32_t next_odometry = 0, next_pose = 0;
  int64_t events = 0;
  while (const lcm::LogEvent* e = reader.next()) {
    ++events;
    ASSERT_EQ(e->datalen, 4);
    int32_t value = 0;
    std::memcpy(&value, e->data, sizeof value);
    if (e->channel == "ODOMETRY") EXPECT_EQ(value, next_odometry++);
    else EXPECT_EQ(value, next_pose++);
    EXPECT_GT(e->timestamp, 0);
  }
  EXPECT_EQ(events, 3300);
  fs::remove(path);
}

// The loss itself happens in LCM's network provider (memq:// queues without a limit): a burst over
// UDP multicast while nobody handles, in a private network namespace (needs root; CI is root). A
// subscriber with LCM's default queue of 30, as lcm-logger has, loses most of it; the Recorder none.
TEST(Recorder, KeepsAMulticastBurstThatLcmsDefaultQueueDrops) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for a private network namespace (unshare CLONE_NEWNET)";
  const fs::path path = fs::temp_directory_path() / ("hmcl_recorder_udp_" + std::to_string(::getpid()) + ".lcmlog");
  int result[2];
  ASSERT_EQ(::pipe(result), 0);
  const pid_t child = ::fork();
  if (child == 0) {  // no gtest here: report counts through the pipe
    ::close(result[0]);
    int64_t counts[3] = {-1, -1, -1};
    if (::unshare(CLONE_NEWNET) == 0 &&
        std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") == 0) {
      lcm::LCM lcm("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608");
      if (lcm.good()) {
        int64_t default_queue = 0;
        lcm_subscription_t* plain = lcm_subscribe(lcm.getUnderlyingLCM(), "ODOMETRY", &countMessage, &default_queue);
        hmcl::Recorder recorder(lcm, "ODOMETRY|POSE_ESTIMATE", path.string());
        publishBurst(lcm);
        ::usleep(500000);  // LCM's receive thread queues the burst meanwhile
        while (lcm.handleTimeout(200) > 0) {
        }
        lcm_unsubscribe(lcm.getUnderlyingLCM(), plain);
        counts[0] = recorder.messages(), counts[1] = recorder.counts().count("ODOMETRY") ? recorder.counts().at("ODOMETRY") : 0;
        counts[2] = default_queue;
      }
    }
    if (::write(result[1], counts, sizeof counts) != sizeof counts) ::_exit(2);
    ::_exit(0);
  }
  ::close(result[1]);
  int64_t counts[3] = {-1, -1, -1};
  const ssize_t got = ::read(result[0], counts, sizeof counts);
  ::close(result[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_EQ(got, static_cast<ssize_t>(sizeof counts));
  if (counts[0] < 0) GTEST_SKIP() << "cannot make a network namespace with multicast on lo ('ip' from iproute2)";
  std::printf("multicast burst: recorder %lld of 3300 (ODOMETRY %lld of 3000); default-queue subscriber %lld of 3000\n",
              static_cast<long long>(counts[0]), static_cast<long long>(counts[1]), static_cast<long long>(counts[2]));
  EXPECT_EQ(counts[0], 3300);
  EXPECT_EQ(counts[1], 3000);
  EXPECT_LT(counts[2], 3000);  // LCM's default queue of 30 dropped part of the burst
  fs::remove(path);
}

TEST(Recorder, AnUncreatableFileIsALogErrorNamingIt) {
  lcm::LCM lcm("memq://");
  try {
    hmcl::Recorder recorder(lcm, ".*", "/nonexistent_dir/x.lcmlog");
    FAIL() << "no error";
  } catch (const hmcl::LogError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.lcmlog"), std::string::npos) << e.what();
  }
}
