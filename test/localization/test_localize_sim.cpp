// hmcl-localize end to end on simulator logs: the real binaries (hmcl-sim → hmcl-odometry →
// hmcl-localize, batch mode), errors measured against the log's GROUND_TRUTH.
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/localization/pose_conversions.hpp"
#include "hmcl/localization/resume_state.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <mrpt/math/wrap2pi.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using hmcl::localization::toPose;
using mrpt::poses::CPose3D;

const std::string kSource = HMCL_SOURCE_DIR;

struct Cmd {
  int rc;
  std::string output;
};

Cmd run(const std::string& command) {
  const std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

struct Errors {
  size_t estimates = 0;
  double max_xy = 0, max_yaw = 0, final_xy = 0, max_z = 0, mean_xy = 0;
  double walked_until_converged = -1;  // first estimate after which xy error stays < 10 cm
};

// Ground truth interpolated at each POSE_ESTIMATE.
Errors evaluate(const std::string& result_log, double skip_until_s = 0) {
  const auto gt = hmcl::readChannel<hmcl::pose_t>(result_log, "GROUND_TRUTH");
  const auto est = hmcl::readChannel<hmcl::pose_cov_t>(result_log, "POSE_ESTIMATE");
  Errors e;
  e.estimates = est.size();
  if (gt.empty() || est.empty()) return e;
  std::vector<double> walked(gt.size(), 0.0);
  for (size_t i = 1; i < gt.size(); ++i)
    walked[i] = walked[i - 1] + std::hypot(gt[i].pos[0] - gt[i - 1].pos[0], gt[i].pos[1] - gt[i - 1].pos[1]);
  size_t g = 0;
  double last_bad_walked = 0;
  bool ever_bad = false;
  for (const auto& p : est) {
    while (g + 1 < gt.size() && gt[g + 1].utime <= p.utime) ++g;
    const size_t h = std::min(g + 1, gt.size() - 1);
    const double s = gt[h].utime == gt[g].utime ? 0.0
                                                : double(p.utime - gt[g].utime) / double(gt[h].utime - gt[g].utime);
    const double x = gt[g].pos[0] + s * (gt[h].pos[0] - gt[g].pos[0]);
    const double y = gt[g].pos[1] + s * (gt[h].pos[1] - gt[g].pos[1]);
    const double z = gt[g].pos[2] + s * (gt[h].pos[2] - gt[g].pos[2]);
    const double yaw = toPose(gt[g].pos, gt[g].orientation).yaw();
    const double xy = std::hypot(p.pos[0] - x, p.pos[1] - y);
    const double yaw_err = std::abs(mrpt::math::wrapToPi(toPose(p.pos, p.orientation).yaw() - yaw));
    if (xy >= 0.10) last_bad_walked = walked[g], ever_bad = true;
    e.final_xy = xy;
    e.mean_xy += xy / double(est.size());
    if (double(p.utime - gt.front().utime) * 1e-6 < skip_until_s) continue;
    e.max_xy = std::max(e.max_xy, xy);
    e.max_yaw = std::max(e.max_yaw, yaw_err);
    e.max_z = std::max(e.max_z, std::abs(p.pos[2] - z));
  }
  e.walked_until_converged = e.final_xy < 0.10 ? (ever_bad ? last_bad_walked : 0.0) : -1;
  std::printf("%s: %zu estimates, mean xy %.4f m, max xy %.4f m, max yaw %.3f deg, max z %.4f m, final xy %.4f m, converged after %.2f m\n",
              fs::path(result_log).filename().c_str(), e.estimates, e.mean_xy, e.max_xy, e.max_yaw * 180 / M_PI, e.max_z,
              e.final_xy, e.walked_until_converged);
  return e;
}

std::string initialPoseArg(const std::string& log) {
  const auto gt = hmcl::readChannel<hmcl::pose_t>(log, "GROUND_TRUTH");
  const CPose3D p = toPose(gt.front().pos, gt.front().orientation);
  std::ostringstream s;
  s << p.x() << "," << p.y() << "," << p.z() << "," << p.roll() << "," << p.pitch() << "," << p.yaw();
  return s.str();
}

class LocalizeSim : public ::testing::Test {
 protected:
  // The simulated input logs are made once per build and shared by every test process (ctest runs
  // each test in its own process, possibly two at a time): a file lock guards the generation, and a
  // stamp of the simulator and odometry binaries decides whether the cached logs are current.
  static void SetUpTestSuite() {
    input_dir_ = fs::path(HMCL_BINARY_DIR) / "test_cache" / "localize_sim";
    fs::create_directories(input_dir_);
    dir_ = fs::temp_directory_path() / ("hmcl_localize_sim_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const int lock = ::open((input_dir_ / ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    ASSERT_GE(lock, 0);
    ::flock(lock, LOCK_EX);
    const std::string stamp = binaryStamp(HMCL_SIM_EXE) + " " + binaryStamp(HMCL_ODOMETRY_EXE);
    std::string cached;
    std::getline(std::ifstream(input_dir_ / "stamp"), cached);
    if (cached != stamp) {
      fs::remove(input_dir_ / "stamp");
      for (const std::string path : {"office_5m", "office_tour"}) {
        const std::string log = (input_dir_ / (path + ".lcmlog")).string();
        const Cmd sim = run(std::string(HMCL_SIM_EXE) + " --quiet --world " + kSource +
                            "/config/worlds/office.yaml --path " + kSource + "/config/paths/" + path +
                            ".yaml --seed 3 --out " + log + " --map-out " + map());
        ASSERT_EQ(sim.rc, 0) << sim.output;
        const Cmd odo = run(std::string(HMCL_ODOMETRY_EXE) + " --config " + kSource +
                            "/config/robots/nao/odometry.yaml --log " + log + " --out " + odoLog(path));
        ASSERT_EQ(odo.rc, 0) << odo.output;
      }
      std::ofstream(input_dir_ / "stamp") << stamp << "\n";
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string binaryStamp(const std::string& path) {
    const auto time = fs::last_write_time(path).time_since_epoch().count();
    return std::to_string(fs::file_size(path)) + ":" + std::to_string(time);
  }

  static std::string odoLog(const std::string& path) { return (input_dir_ / (path + "_odo.lcmlog")).string(); }
  static std::string map() { return (input_dir_ / "office.bt").string(); }

  static Cmd localize(const std::string& config, const std::string& in, const std::string& out, const std::string& init) {
    return run(std::string(HMCL_LOCALIZE_EXE) + " --config " + kSource + "/config/localization/" + config +
               " --map " + map() + " --log " + in + " --out " + out + " " + init);
  }

  static inline fs::path dir_;        // this process's outputs
  static inline fs::path input_dir_;  // shared simulated inputs
};

TEST_F(LocalizeSim, LaserRaycastingTracksThe5mOfficeWalkWithin5cmAnd3deg) {
  const std::string in = odoLog("office_5m"), out = (dir_ / "raycast.lcmlog").string();
  const Cmd r = localize("nao_laser.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("0 all-unlikely updates"));
  const Errors e = evaluate(out);
  EXPECT_GT(e.estimates, 80u);
  EXPECT_LT(e.max_xy, 0.05);
  EXPECT_LT(e.max_yaw, 3.0 * M_PI / 180);
  EXPECT_LT(e.max_z, 0.08);
  // Covariance is a real one: positive, and consistent in size with the errors.
  const auto est = hmcl::readChannel<hmcl::pose_cov_t>(out, "POSE_ESTIMATE");
  EXPECT_GT(est.back().covariance[0][0], 1e-6);
  EXPECT_LT(std::sqrt(est.back().covariance[0][0]), 0.1);
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(out, "LOCALIZATION_STATUS");
  ASSERT_EQ(status.size(), est.size());
  EXPECT_EQ(status.back().mode, hmcl::localization_status_t::TRACKING);
  EXPECT_EQ(status.back().num_particles, 500);
  EXPECT_EQ(status.back().num_updates, static_cast<int64_t>(est.size()));
  EXPECT_GT(status.back().effective_sample_size, 1.0f);
  // PARTICLES: every particle (500 <= publish_particles_max), log_weight = log(w / Σw).
  const auto clouds = hmcl::readChannel<hmcl::particle_cloud_t>(out, "PARTICLES");
  ASSERT_GT(clouds.size(), 10u);
  for (const auto& cloud : clouds) {
    ASSERT_EQ(cloud.num_particles, 500);
    double sum = 0;
    for (float l : cloud.log_weight) sum += std::exp(double(l));
    ASSERT_NEAR(sum, 1.0, 1e-4) << "at utime " << cloud.utime;
  }
}

TEST_F(LocalizeSim, LaserEndpointTracksAndBatchRunsAreDeterministic) {
  const std::string in = odoLog("office_5m");
  const std::string a = (dir_ / "endpoint_a.lcmlog").string(), b = (dir_ / "endpoint_b.lcmlog").string();
  const std::string init = "--initial-pose " + initialPoseArg(in);
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", in, a, init).rc, 0);
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", in, b, init).rc, 0);
  const Errors e = evaluate(a);
  EXPECT_LT(e.max_xy, 0.05);
  EXPECT_LT(e.max_yaw, 3.0 * M_PI / 180);
  const auto pa = hmcl::readChannel<hmcl::pose_cov_t>(a, "POSE_ESTIMATE");
  const auto pb = hmcl::readChannel<hmcl::pose_cov_t>(b, "POSE_ESTIMATE");
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].utime, pb[i].utime);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(pa[i].pos[k], pb[i].pos[k]) << i;
  }
}

TEST_F(LocalizeSim, DepthCameraTracks) {
  const std::string in = odoLog("office_5m"), out = (dir_ / "depth.lcmlog").string();
  const Cmd r = localize("nao_depth.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e = evaluate(out);
  EXPECT_GT(e.estimates, 80u);
  EXPECT_LT(e.max_xy, 0.10);
  EXPECT_LT(e.max_yaw, 3.0 * M_PI / 180);
}

TEST_F(LocalizeSim, GlobalLocalizationConvergesWithin10cmWithin3mOfWalking) {
  const std::string in = odoLog("office_tour"), out = (dir_ / "global.lcmlog").string();
  const Cmd r = localize("nao_laser_endpoint.yaml", in, out, "--global");
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e = evaluate(out);
  ASSERT_GE(e.walked_until_converged, 0.0) << "did not converge";
  EXPECT_LE(e.walked_until_converged, 3.0);
  EXPECT_LT(e.final_xy, 0.10);
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(out, "LOCALIZATION_STATUS");
  EXPECT_EQ(status.front().mode, hmcl::localization_status_t::GLOBAL);
  // common.yaml's 600 per m² of the office's 71.7 m² of standable floor (more than its fixed 20000).
  EXPECT_EQ(status.front().num_particles, 43015);
  EXPECT_EQ(status.back().mode, hmcl::localization_status_t::TRACKING);
  EXPECT_EQ(status.back().num_particles, 500);
}

// Cuts [from_s, to_s) out of a log: the robot "teleports" from where it was at from_s to where it
// was at to_s. Later events move back in time by the cut; odometry is rebased so that it stays
// continuous (it does not see the teleport); GROUND_TRUTH jumps.
void kidnap(const std::string& in, const std::string& out, double from_s, double to_s) {
  hmcl::LogReader reader(in);
  hmcl::LogWriter writer(out);
  int64_t t0 = -1, cut_from = 0, cut_to = 0;
  std::optional<CPose3D> odo_before, odo_after;
  while (const auto* e = reader.next()) {
    if (t0 < 0) {
      t0 = e->timestamp;
      cut_from = t0 + static_cast<int64_t>(from_s * 1e6);
      cut_to = t0 + static_cast<int64_t>(to_s * 1e6);
    }
    const int size = static_cast<int>(e->datalen);
    if (e->timestamp < cut_from) {
      if (e->channel == "ODOMETRY") {
        hmcl::odometry_t m;
        m.decode(e->data, 0, size);
        odo_before = toPose(m.pos, m.orientation);
      }
      writer.writeRaw(e->channel, e->timestamp, e->data, size);
      continue;
    }
    if (e->timestamp < cut_to) continue;
    const int64_t shift = cut_to - cut_from, t = e->timestamp - shift;
    auto retime = [&](auto msg) {
      msg.decode(e->data, 0, size);
      msg.utime -= shift;
      if constexpr (std::is_same_v<decltype(msg), hmcl::odometry_t>) {
        const CPose3D now = toPose(msg.pos, msg.orientation);
        if (!odo_after) odo_after = now;
        hmcl::localization::toArrays(*odo_before + (now - *odo_after), msg.pos, msg.orientation);
      }
      writer.write(e->channel, t, msg);
    };
    if (e->channel == "ODOMETRY") retime(hmcl::odometry_t{});
    else if (e->channel == "GROUND_TRUTH") retime(hmcl::pose_t{});
    else if (e->channel == "JOINT_STATE") retime(hmcl::joint_state_t{});
    else if (e->channel == "IMU") retime(hmcl::ins_t{});
    else if (e->channel == "FOOT_CONTACT") retime(hmcl::foot_contact_t{});
    else if (e->channel == "SCAN") retime(hmcl::planar_lidar_t{});
    else if (e->channel == "DEPTH_POINTS") retime(hmcl::point_cloud_t{});
  }
}

// Seeds 1-5. Every seed reports LOST within 5 s of the kidnap (issue 13). Not every seed recovers:
// the probe often takes the office's mirror pose (yaw off by 180°, map agreement 0.7-0.8) and ends
// 5.4 m off; measured 2 of 5 recovered to 2.7-2.8 cm (docs/localization.md, "Measured limits").
TEST_F(LocalizeSim, KidnappedRobotIsRecovered) {
  // office_tour: cut 25 s of walking (about 2.5 m and a 90° turn) out of the middle.
  const std::string in = (dir_ / "kidnapped.lcmlog").string();
  kidnap(odoLog("office_tour"), in, 20.0, 45.0);
  // The kidnap: where the ground truth jumps.
  const auto gt = hmcl::readChannel<hmcl::pose_t>(in, "GROUND_TRUTH");
  int64_t kidnap_utime = -1;
  for (size_t i = 1; i < gt.size() && kidnap_utime < 0; ++i)
    if (std::hypot(gt[i].pos[0] - gt[i - 1].pos[0], gt[i].pos[1] - gt[i - 1].pos[1]) > 1.0) kidnap_utime = gt[i].utime;
  ASSERT_GT(kidnap_utime, 0);
  // Recovery from a kidnap this large succeeds in about half of the runs (11 of 20 seeds; 4 of 20
  // without lost.relative_agreement, docs/localization.md): over 20 seeds one unlucky seed does
  // not decide (at a 50 % rate, fewer than 6 of 20 has p = 0.021).
  int recovered = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const std::string out = (dir_ / ("kidnapped_result_" + std::to_string(seed) + ".lcmlog")).string();
    const Cmd r = localize("nao_laser_endpoint.yaml", in, out,
                           "--initial-pose " + initialPoseArg(in) + " --set filter.seed=" + std::to_string(seed));
    ASSERT_EQ(r.rc, 0) << r.output;
    const Errors e = evaluate(out);
    int64_t first_lost = -1;
    for (const auto& s : hmcl::readChannel<hmcl::localization_status_t>(out, "LOCALIZATION_STATUS"))
      if (s.mode == hmcl::localization_status_t::LOST && s.utime >= kidnap_utime && first_lost < 0) first_lost = s.utime;
    EXPECT_GE(first_lost, 0) << "seed " << seed << ": the kidnap was not noticed";
    EXPECT_LE(static_cast<double>(first_lost - kidnap_utime) * 1e-6, 5.0) << "seed " << seed << ": LOST too late";
    recovered += e.final_xy < 0.10;
  }
  EXPECT_GE(recovered, 6);
}

// Issue 13 item 5: worlds that differ from their maps (unmapped furniture, doors, glass, people;
// docs/simulator.md), tracked with the shipped settings of both range models. The full figures
// over 10 walks each are in docs/results.md (scripts/experiments.sh).
TEST_F(LocalizeSim, WorldsThatDifferFromTheirMapsAreTrackedWithShippedSettings) {
  struct Case {
    std::string world, path, map;
    double raycast_mean, endpoint_mean;  // [m] bounds on the mean xy error
  };
  std::vector<Case> cases = {{"office_mismatch", "office_5m", map(), 0.04, 0.08}};
  const std::string geb079 = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (fs::exists(geb079)) cases.push_back({"geb079_mismatch", "geb079_corridor_5m", geb079, 0.05, 0.15});
  else std::cout << "geb079_mismatch left out: " << geb079 << " not found (../shared/data)\n";
  for (const Case& c : cases) {
    const std::string log = (dir_ / (c.world + ".lcmlog")).string(), odo = (dir_ / (c.world + "_odo.lcmlog")).string();
    const Cmd sim = run(std::string(HMCL_SIM_EXE) + " --quiet --world " + kSource + "/config/worlds/" + c.world +
                        ".yaml --path " + kSource + "/config/paths/" + c.path + ".yaml --seed 1 --out " + log);
    ASSERT_EQ(sim.rc, 0) << sim.output;
    const Cmd odometry = run(std::string(HMCL_ODOMETRY_EXE) + " --config " + kSource +
                             "/config/robots/nao/odometry.yaml --log " + log + " --out " + odo);
    ASSERT_EQ(odometry.rc, 0) << odometry.output;
    for (const std::string model : {"nao_laser", "nao_laser_endpoint"}) {
      const std::string out = (dir_ / (c.world + "_" + model + ".lcmlog")).string();
      const Cmd r = run(std::string(HMCL_LOCALIZE_EXE) + " --config " + kSource + "/config/localization/" + model +
                        ".yaml --map " + c.map + " --log " + odo + " --out " + out + " --initial-pose " +
                        initialPoseArg(odo));
      ASSERT_EQ(r.rc, 0) << r.output;
      const Errors e = evaluate(out);
      EXPECT_GT(e.estimates, 100u) << c.world << " " << model;
      EXPECT_LT(e.max_xy, 0.3) << c.world << " " << model << ": lost track";
      EXPECT_LT(e.mean_xy, model == "nao_laser" ? c.raycast_mean : c.endpoint_mean) << c.world << " " << model;
    }
  }
}

// An uncalibrated robot whose odometry drifts (the simulator's 8 % short steps, lateral and yaw
// drift): with the calibrated (narrow) noise but the identity drift matrix, the filter lags behind
// the truth unless it learns the drift while tracking (motion.learn_drift, on in common.yaml).
TEST_F(LocalizeSim, OdometryDriftIsLearnedWhileTracking) {
  const std::string in = odoLog("office_tour");
  const std::string config = (dir_ / "narrow_noise.yaml").string();
  std::ofstream(config) << "include: [" << kSource << "/config/localization/nao_laser.yaml]\n"
                        << "motion:\n  noise_matrix: [[0.029, 0.036, 0.0085], [0.025, 0.042, 0.0087], [0.052, 0.058, 0.027]]\n";
  const auto runWith = [&](const std::string& name, const std::string& extra) {
    const std::string out = (dir_ / name).string();
    const Cmd r = run(std::string(HMCL_LOCALIZE_EXE) + " --config " + config + " --map " + map() + " --log " + in +
                      " --out " + out + " --initial-pose " + initialPoseArg(in) + extra);
    EXPECT_EQ(r.rc, 0) << r.output;
    return std::make_pair(evaluate(out), r.output);
  };
  const auto [learned, learned_output] = runWith("drift_learned.lcmlog", "");
  const auto [fixed, fixed_output] = runWith("drift_fixed.lcmlog", " --set motion.learn_drift.enabled=false");
  const size_t at = learned_output.find("x scale ");
  ASSERT_NE(at, std::string::npos) << learned_output;
  const double x_scale = std::stod(learned_output.substr(at + 8));
  EXPECT_GT(x_scale, 0.88);  // the simulated steps are 8 % shorter than the odometry says
  EXPECT_LT(x_scale, 0.96);
  EXPECT_EQ(fixed_output.find("odometry drift learned"), std::string::npos);
  EXPECT_LT(learned.mean_xy, 0.75 * fixed.mean_xy);
  EXPECT_LT(learned.max_xy, 0.08);
}

TEST_F(LocalizeSim, InitialPoseOutsideTheMapIsAClearError) {
  const Cmd r = localize("nao_laser.yaml", odoLog("office_5m"), (dir_ / "x.lcmlog").string(),
                         "--initial-pose 50,50,0.3,0,0,0");
  EXPECT_EQ(r.rc, 1);
  EXPECT_THAT(r.output, ::testing::HasSubstr("hmcl-localize: error: initial pose (50, 50, 0.3) is outside the map's bounds"));
}

TEST_F(LocalizeSim, UnknownTermTypeAndMismatchedMaxRangeAreClearErrors) {
  const std::string cfg = (dir_ / "bad.yaml").string();
  const auto run_with = [&](const std::string& observation) {
    std::ofstream(cfg) << "include: " << kSource << "/config/localization/nao_laser.yaml\nobservation:\n" << observation;
    return run(std::string(HMCL_LOCALIZE_EXE) + " --config " + cfg + " --map " + map() + " --log " +
               odoLog("office_5m") + " --out " + (dir_ / "y.lcmlog").string());
  };
  const Cmd unknown = run_with("  - {type: raycasting, sensor: laser}\n");
  EXPECT_EQ(unknown.rc, 1);
  EXPECT_THAT(unknown.output, ::testing::HasSubstr("key 'observation.0.type': unknown observation term type 'raycasting' "
                                                   "(known: attitude, endpoint, height, raycast)"));
  const Cmd mismatch = run_with("  - {type: height}\n  - {type: raycast, sensor: laser, max_range: 4.0}\n");
  EXPECT_EQ(mismatch.rc, 1);
  EXPECT_THAT(mismatch.output, ::testing::HasSubstr("key 'observation.1.max_range': 4 differs from sensors.laser.max_range 5.6"));
  const Cmd no_sensor = run_with("  - {type: endpoint, sensor: lidar}\n");
  EXPECT_EQ(no_sensor.rc, 1);
  EXPECT_THAT(no_sensor.output, ::testing::HasSubstr("key 'observation.0.sensor': no sensor 'lidar' under sensors:"));
}

// Mean particle count over the TRACKING updates.
double meanTrackingParticles(const std::string& log) {
  double sum = 0;
  int n = 0;
  for (const auto& s : hmcl::readChannel<hmcl::localization_status_t>(log, "LOCALIZATION_STATUS"))
    if (s.mode == hmcl::localization_status_t::TRACKING) sum += s.num_particles, ++n;
  return n ? sum / n : 0.0;
}

TEST_F(LocalizeSim, KldSamplingTracksWithFewParticlesAndGlobalStartsAtMax) {
  const std::string in = odoLog("office_5m"), fixed = (dir_ / "fixed.lcmlog").string(), kld = (dir_ / "kld.lcmlog").string();
  const std::string init = "--initial-pose " + initialPoseArg(in);
  ASSERT_EQ(localize("nao_laser.yaml", in, fixed, init).rc, 0);
  const Cmd r = localize("nao_laser_kld.yaml", in, kld, init);
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e_fixed = evaluate(fixed), e_kld = evaluate(kld);
  const double particles = meanTrackingParticles(kld);
  std::printf("KLD: mean %.1f particles while tracking (max 20000), mean xy %.4f m vs %.4f m with 500\n", particles,
              e_kld.mean_xy, e_fixed.mean_xy);
  EXPECT_GE(particles, 200.0);              // min_particles
  EXPECT_LE(particles, 0.2 * 20000);
  EXPECT_LE(e_kld.mean_xy, std::max(1.1 * e_fixed.mean_xy, e_fixed.mean_xy + 0.002));
  EXPECT_LT(e_kld.max_xy, 0.05);

  const std::string global = (dir_ / "kld_global.lcmlog").string();
  ASSERT_EQ(localize("nao_laser_kld.yaml", odoLog("office_tour"), global, "--global").rc, 0);
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(global, "LOCALIZATION_STATUS");
  ASSERT_FALSE(status.empty());
  std::printf("KLD global: %d particles after the first update, %d at the end\n", status.front().num_particles,
              status.back().num_particles);
  EXPECT_EQ(status.front().mode, hmcl::localization_status_t::GLOBAL);
  EXPECT_EQ(status.back().mode, hmcl::localization_status_t::TRACKING);
  EXPECT_LE(status.back().num_particles, 4000);
  EXPECT_LT(evaluate(global).final_xy, 0.10);
}

TEST_F(LocalizeSim, LaserAndDepthFusedInOneFilterTrack) {
  const std::string in = odoLog("office_5m"), out = (dir_ / "fused.lcmlog").string();
  const Cmd r = localize("nao_laser_depth.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e = evaluate(out);
  EXPECT_GT(e.estimates, 80u);
  EXPECT_LT(e.max_xy, 0.05);
  EXPECT_LT(e.max_yaw, 3.0 * M_PI / 180);
  EXPECT_THAT(r.output, ::testing::HasSubstr("0 all-unlikely updates"));
}

// Copies a log, letting `edit` change, drop (return false) or keep each event.
template <class Edit>
void editLog(const std::string& in, const std::string& out, Edit edit) {
  hmcl::LogReader reader(in);
  hmcl::LogWriter writer(out);
  while (const auto* e = reader.next()) {
    std::vector<uint8_t> data(static_cast<const uint8_t*>(e->data), static_cast<const uint8_t*>(e->data) + e->datalen);
    int64_t t = e->timestamp;
    if (edit(e->channel, t, data)) writer.writeRaw(e->channel, t, data.data(), static_cast<int>(data.size()));
  }
}

// Copies a log; `before(writer, t)` runs before each event is copied (to insert messages).
template <class Before>
void editLogWithPrefix(const std::string& in, const std::string& out, Before before) {
  hmcl::LogReader reader(in);
  hmcl::LogWriter writer(out);
  while (const auto* e = reader.next()) {
    before(writer, e->timestamp);
    writer.writeRaw(e->channel, e->timestamp, e->data, static_cast<int>(e->datalen));
  }
}

template <class Msg, class F>
void modify(std::vector<uint8_t>& data, F f) {
  Msg m{};
  m.decode(data.data(), 0, static_cast<int>(data.size()));
  f(m);
  data.resize(static_cast<size_t>(m.getEncodedSize()));
  m.encode(data.data(), 0, static_cast<int>(data.size()));
}

std::vector<hmcl::pose_cov_t> estimates(const std::string& log) { return hmcl::readChannel<hmcl::pose_cov_t>(log, "POSE_ESTIMATE"); }

TEST_F(LocalizeSim, ScansDelayedPastLaterOdometryGiveTheSameEstimates) {
  // Every scan is written after the next few odometry messages (as a slow network would deliver
  // it): the filter assembles by utime, so nothing changes.
  const std::string in = odoLog("office_5m"), shuffled = (dir_ / "shuffled.lcmlog").string();
  std::vector<std::pair<std::string, std::vector<uint8_t>>> held;
  {
    hmcl::LogReader reader(in);
    hmcl::LogWriter writer(shuffled);
    int odometry_since_scan = 0;
    while (const auto* e = reader.next()) {
      std::vector<uint8_t> data(static_cast<const uint8_t*>(e->data), static_cast<const uint8_t*>(e->data) + e->datalen);
      if (e->channel == "SCAN") {
        held.emplace_back(e->channel, data);
        odometry_since_scan = 0;
        continue;
      }
      writer.writeRaw(e->channel, e->timestamp, data.data(), static_cast<int>(data.size()));
      if (e->channel == "ODOMETRY" && ++odometry_since_scan == 3) {
        for (auto& h : held) writer.writeRaw(h.first, e->timestamp, h.second.data(), static_cast<int>(h.second.size()));
        held.clear();
      }
    }
  }
  const std::string init = "--initial-pose " + initialPoseArg(in);
  const std::string a = (dir_ / "ordered_result.lcmlog").string(), b = (dir_ / "shuffled_result.lcmlog").string();
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", in, a, init).rc, 0);
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", shuffled, b, init).rc, 0);
  const auto pa = estimates(a), pb = estimates(b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 80u);
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].utime, pb[i].utime);
    ASSERT_EQ(pa[i].pos[0], pb[i].pos[0]) << i;
  }
}

TEST_F(LocalizeSim, SensorDropoutOf10sIsBridgedByOdometry) {
  const std::string in = (dir_ / "dropout.lcmlog").string(), out = (dir_ / "dropout_result.lcmlog").string();
  int64_t t0 = -1;
  int dropped = 0;
  editLog(odoLog("office_5m"), in, [&](const std::string& channel, int64_t& t, std::vector<uint8_t>&) {
    if (t0 < 0) t0 = t;
    const bool drop = channel == "SCAN" && t - t0 > 15000000 && t - t0 < 25000000;
    dropped += drop;
    return !drop;
  });
  EXPECT_GT(dropped, 90);
  const Cmd r = localize("nao_laser.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e = evaluate(out);
  EXPECT_LT(e.max_xy, 0.15);  // about 1 m on drifting odometry alone
  EXPECT_LT(e.final_xy, 0.05);
}

TEST_F(LocalizeSim, NaNRangesAreIgnored) {
  const std::string in = (dir_ / "nan.lcmlog").string(), out = (dir_ / "nan_result.lcmlog").string();
  editLog(odoLog("office_5m"), in, [&](const std::string& channel, int64_t&, std::vector<uint8_t>& data) {
    if (channel == "SCAN")
      modify<hmcl::planar_lidar_t>(data, [](hmcl::planar_lidar_t& m) {
        for (size_t k = 0; k < m.ranges.size(); k += 3) m.ranges[k] = NAN;  // a third of every scan
      });
    return true;
  });
  const Cmd r = localize("nao_laser.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  const Errors e = evaluate(out);
  EXPECT_GT(e.estimates, 80u);
  EXPECT_LT(e.max_xy, 0.05);
}

TEST_F(LocalizeSim, OdometryJumpIsReported) {
  const std::string in = (dir_ / "jump.lcmlog").string(), out = (dir_ / "jump_result.lcmlog").string();
  int64_t t0 = -1;
  editLog(odoLog("office_5m"), in, [&](const std::string& channel, int64_t& t, std::vector<uint8_t>& data) {
    if (t0 < 0) t0 = t;
    if (channel == "ODOMETRY" && t - t0 > 20000000)
      modify<hmcl::odometry_t>(data, [](hmcl::odometry_t& m) { m.pos[0] += 1.0; });  // a 1 m glitch, then offset
    return true;
  });
  const Cmd r = localize("nao_laser_endpoint.yaml", in, out, "--initial-pose " + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("1 odometry jumps"));
  EXPECT_THAT(r.output, ::testing::HasSubstr("warning: odometry jump beyond filter.max_odometry_jump"));
}

// Writes `in` with an INITIAL_POSE message (truth at the start, covariance `variance_xy` on x, y)
// in front of everything.
void withInitialPoseMessage(const std::string& in, const std::string& out, double variance_xy) {
  const auto gt = hmcl::readChannel<hmcl::pose_t>(in, "GROUND_TRUTH");
  hmcl::pose_cov_t init{};
  init.utime = gt.front().utime;
  std::copy(gt.front().pos, gt.front().pos + 3, init.pos);
  std::copy(gt.front().orientation, gt.front().orientation + 4, init.orientation);
  const double diag[6] = {variance_xy, variance_xy, 1e-4, 1e-4, 1e-4, 2.5e-3};
  for (int k = 0; k < 6; ++k) init.covariance[k][k] = diag[k];
  bool written = false;
  editLogWithPrefix(in, out, [&](hmcl::LogWriter& w, int64_t t) {
    if (!written) w.write("INITIAL_POSE", t, init), written = true;
  });
}

// Issue 13 item 4: LOST means lost. Odometry that jumps 2 m (a glitch that stays: every later
// message is offset) moves every particle 2 m off; the filter must say LOST within 5 s of its
// error exceeding 1 m, unless it is back below 1 m by then.
TEST_F(LocalizeSim, TwoMetreOdometryJumpIsReportedLostWithin5s) {
  const std::string in = (dir_ / "jump2.lcmlog").string();
  int64_t t0 = -1;
  editLog(odoLog("office_5m"), in, [&](const std::string& channel, int64_t& t, std::vector<uint8_t>& data) {
    if (t0 < 0) t0 = t;
    if (channel == "ODOMETRY" && t - t0 > 20000000)
      modify<hmcl::odometry_t>(data, [](hmcl::odometry_t& m) { m.pos[0] += 2.0; });
    return true;
  });
  // 12 filter seeds per model: LOST within 5 s in every run, and back below 1 m in 12 of 12 (both
  // models). Without lost.relative_agreement ray casting came back in 7 of 12: in the others the
  // search re-converged onto a pose 2 m off that the room's parallel walls half explain (map
  // agreement 0.5 > lost.track_agreement) and stayed there (docs/localization.md).
  for (const std::string config : {"nao_laser.yaml", "nao_laser_endpoint.yaml"}) {
  int recovered = 0;
  for (int seed = 1; seed <= 12; ++seed) {
    const std::string out = (dir_ / ("jump2_" + config + std::to_string(seed) + ".lcmlog")).string();
    const Cmd r = localize(config, in, out, "--initial-pose " + initialPoseArg(in) + " --set filter.seed=" + std::to_string(seed));
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto gt = hmcl::readChannel<hmcl::pose_t>(out, "GROUND_TRUTH");
    const auto est = hmcl::readChannel<hmcl::pose_cov_t>(out, "POSE_ESTIMATE");
    const auto status = hmcl::readChannel<hmcl::localization_status_t>(out, "LOCALIZATION_STATUS");
    ASSERT_FALSE(gt.empty());
    auto error = [&](const hmcl::pose_cov_t& p) {  // xy error against the latest ground truth
      size_t g = 0;
      while (g + 1 < gt.size() && gt[g + 1].utime <= p.utime) ++g;
      return std::hypot(p.pos[0] - gt[g].pos[0], p.pos[1] - gt[g].pos[1]);
    };
    int64_t off_since = -1, back_at = -1;
    for (const auto& p : est) {
      if (off_since < 0 && error(p) > 1.0) off_since = p.utime;
      else if (off_since >= 0 && back_at < 0 && error(p) < 1.0) back_at = p.utime;
    }
    ASSERT_GE(off_since, 0) << config << ": the jump never put the estimate 1 m off";
    int64_t lost_at = -1;
    for (const auto& s : status)
      if (s.mode == hmcl::localization_status_t::LOST && s.utime >= off_since - 2000000 && lost_at < 0) lost_at = s.utime;
    const double off_s = static_cast<double>(off_since - t0) * 1e-6;
    std::printf("%s seed %d: > 1 m off at %.1f s, LOST at %.1f s, back below 1 m at %.1f s\n", config.c_str(), seed, off_s,
                lost_at < 0 ? -1.0 : static_cast<double>(lost_at - t0) * 1e-6,
                back_at < 0 ? -1.0 : static_cast<double>(back_at - t0) * 1e-6);
    // Measured: both models LOST at the jump (20.1 s), back below 1 m at 28.6-38.4 s (recovery
    // tries poses around where the jump would put the robot had it been a glitch).
    recovered += back_at >= 0;
    const bool back_within_5s = back_at >= 0 && static_cast<double>(back_at - off_since) * 1e-6 <= 5.0;
    if (!back_within_5s) {
      ASSERT_GE(lost_at, 0) << config << " seed " << seed << ": never LOST after the jump";
      EXPECT_LE(static_cast<double>(lost_at - off_since) * 1e-6, 5.0) << config << " seed " << seed << ": LOST too late";
    }
  }
  EXPECT_GE(recovered, 10) << config << ": recovered from the jump in " << recovered << " of 12 runs";
  }
}

TEST_F(LocalizeSim, InitialPoseMessageStartsTrackingAndAHugeOneStartsGlobal) {
  const std::string tracked = (dir_ / "init_msg.lcmlog").string(), global = (dir_ / "init_global.lcmlog").string();
  withInitialPoseMessage(odoLog("office_5m"), tracked, 0.0025);
  withInitialPoseMessage(odoLog("office_tour"), global, 1e6);
  const std::string a = (dir_ / "init_msg_result.lcmlog").string(), b = (dir_ / "init_global_result.lcmlog").string();
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", tracked, a, "").rc, 0);
  const Errors e = evaluate(a);
  EXPECT_GT(e.estimates, 80u);
  EXPECT_LT(e.max_xy, 0.05);
  ASSERT_EQ(localize("nao_laser_endpoint.yaml", global, b, "").rc, 0);
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(b, "LOCALIZATION_STATUS");
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.front().mode, hmcl::localization_status_t::GLOBAL);
  EXPECT_LT(evaluate(b).final_xy, 0.10);
}

// A hostile bus: the raw simulator log with, after every event, one noise packet on a random hmcl
// input channel: random bytes, a truncated copy of a recent message, or a well-formed message with
// absurd values (NaN, inf, zero or huge quaternions, negative or huge counts, 1e9 ranges, time going
// backwards or jumping by days, joints missing or unknown, covariances not positive definite).
// hmcl-odometry and hmcl-localize run over it (batch replay): they must not crash, must count what
// they rejected (summary line and LOCALIZATION_STATUS.num_rejected), and must estimate within 5 cm
// of the same replay without the noise.
class HostileNoise {
 public:
  explicit HostileNoise(uint32_t seed) : rng_(seed) {}

  // Noise packets to write after an event of `channel` (whose bytes are kept as the channel's latest).
  std::vector<std::pair<std::string, std::vector<uint8_t>>> after(const std::string& channel,
                                                                  const std::vector<uint8_t>& data, int64_t utime) {
    latest_[channel] = data;
    now_ = utime;
    const std::vector<std::string> channels = {"JOINT_STATE", "IMU",          "FOOT_CONTACT", "SCAN",
                                               "DEPTH_POINTS", "ODOMETRY",    "INITIAL_POSE"};
    const std::string target = channels[pick(channels.size())];
    std::vector<uint8_t> packet;
    const int kind = static_cast<int>(pick(3));
    if (kind == 0) {  // random bytes, sometimes with the right type hash in front
      packet.resize(pick(300));
      for (auto& b : packet) b = static_cast<uint8_t>(pick(256));
      if (latest_.count(target) && packet.size() >= 8 && pick(2))
        std::copy(latest_[target].begin(), latest_[target].begin() + 8, packet.begin());
    } else if (kind == 1 && latest_.count(target)) {  // truncated
      packet = latest_[target];
      packet.resize(pick(packet.size()));
    } else {
      packet = absurd(target);
    }
    ++counts_[target];
    return {{target, packet}};
  }
  const std::map<std::string, int>& counts() const { return counts_; }

 private:
  size_t pick(size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  double weird() {
    const double values[] = {NAN, INFINITY, -INFINITY, 1e9, -1e9, 0.0};
    return values[pick(6)];
  }
  // A utime no module may use: backwards by 0.1 s or 10 s, or days ahead or behind.
  int64_t badTime() {
    const int64_t offsets[] = {-100000, -10000000, 86400000000LL * 3, -86400000000LL * 3};
    return now_ + offsets[pick(4)];
  }
  template <class Msg>
  std::vector<uint8_t> encoded(const Msg& m) {
    std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
    m.encode(out.data(), 0, static_cast<int>(out.size()));
    return out;
  }
  template <class Msg>
  Msg latest(const std::string& channel) {
    Msg m{};
    if (latest_.count(channel)) m.decode(latest_[channel].data(), 0, static_cast<int>(latest_[channel].size()));
    return m;
  }
  static void putInt32(std::vector<uint8_t>& b, size_t at, int32_t v) {
    for (int k = 0; k < 4 && at + k < b.size(); ++k) b[at + k] = static_cast<uint8_t>(uint32_t(v) >> (24 - 8 * k));
  }

  std::vector<uint8_t> absurd(const std::string& channel) {
    const bool bad_time = pick(2);  // else: values absurd at a plausible time
    if (channel == "JOINT_STATE") {
      auto m = latest<hmcl::joint_state_t>(channel);
      if (m.num_joints == 0) return {};
      switch (pick(4)) {
        case 0: m.joint_position[pick(m.joint_position.size())] = NAN; break;
        case 1: {  // a leg or head joint missing
          const auto k = static_cast<std::ptrdiff_t>(pick(m.joint_name.size()));
          m.joint_name.erase(m.joint_name.begin() + k), m.joint_position.erase(m.joint_position.begin() + k);
          m.joint_velocity.erase(m.joint_velocity.begin() + k), m.joint_effort.erase(m.joint_effort.begin() + k);
          --m.num_joints;
          break;
        }
        case 2: m.joint_name[pick(m.joint_name.size())] = "NoSuchJoint"; break;
        default: m.utime = badTime(); break;
      }
      if (bad_time) m.utime = badTime();
      auto b = encoded(m);
      if (pick(4) == 0) b[16] = 0xff, b[17] = 0x00;  // negative count
      return b;
    }
    if (channel == "IMU") {
      auto m = latest<hmcl::ins_t>(channel);
      const double q = weird();
      for (double& v : m.quat) v = q;
      if (bad_time) m.utime = badTime(), m.quat[0] = 1, m.quat[1] = m.quat[2] = m.quat[3] = 0;
      return encoded(m);
    }
    if (channel == "FOOT_CONTACT") {
      auto m = latest<hmcl::foot_contact_t>(channel);
      m.left_force = NAN, m.right_force = INFINITY;
      if (bad_time) m = latest<hmcl::foot_contact_t>(channel), m.utime = badTime();
      return encoded(m);
    }
    if (channel == "SCAN") {
      auto m = latest<hmcl::planar_lidar_t>(channel);
      if (bad_time) {  // 1e9 ranges from the past or the far future, or NaN angles
        for (float& r : m.ranges) r = 1e9f;
        m.utime = badTime();
        if (pick(2)) m.rad0 = NAN, m.utime = now_ + 1;
        return encoded(m);
      }
      auto b = encoded(m);
      putInt32(b, 16, pick(2) ? -1000 : 1000000000);  // negative or 10^9 ranges claimed
      return b;
    }
    if (channel == "DEPTH_POINTS") {
      hmcl::point_cloud_t m{};
      m.utime = bad_time ? badTime() : now_;
      m.num_points = 3;
      m.points = {{NAN, 0, 0}, {1e9f, 1e9f, 1e9f}, {INFINITY, 1, 1}};
      auto b = encoded(m);
      if (pick(2)) putInt32(b, 16, -7);
      return b;
    }
    if (channel == "ODOMETRY") {
      auto m = latest<hmcl::odometry_t>(channel);
      if (!latest_.count(channel)) m.utime = now_, m.orientation[0] = 1, m.torso_height = 0.3;  // none on the bus yet
      if (bad_time) {
        m.utime = badTime();
        m.pos[0] += 1e9;
      } else {
        const double w = weird();
        switch (pick(3)) {
          case 0: m.pos[pick(3)] = w; break;
          case 1: m.torso_height = std::isfinite(w) ? NAN : w; break;
          default: for (double& v : m.orientation) v = 0; break;  // zero quaternion
        }
        if (std::isfinite(m.pos[0]) && std::isfinite(m.pos[1]) && std::isfinite(m.pos[2]) && std::isfinite(m.torso_height))
          for (double& v : m.orientation) v = 0;
      }
      return encoded(m);
    }
    // INITIAL_POSE: never valid (a valid one would legitimately move the filter).
    hmcl::pose_cov_t m{};
    m.utime = bad_time ? badTime() : now_;
    m.orientation[0] = 1;
    for (int k = 0; k < 6; ++k) m.covariance[k][k] = 0.01;
    switch (pick(3)) {
      case 0: m.covariance[2][2] = -1; break;
      case 1: m.covariance[0][0] = NAN; break;
      default: m.orientation[0] = 0; break;
    }
    return encoded(m);
  }

  std::mt19937 rng_;
  int64_t now_ = 0;
  std::map<std::string, std::vector<uint8_t>> latest_;
  std::map<std::string, int> counts_;
};

// The integer right before the last occurrence of `label` ("12 undecodable" -> 12), -1 if absent.
int64_t numberBefore(const std::string& text, const std::string& label) {
  const size_t at = text.rfind(label);
  if (at == std::string::npos) return -1;
  size_t begin = at;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(text[begin - 1]))) --begin;
  return begin == at ? -1 : std::atoll(text.c_str() + begin);
}

int64_t numberAfter(const std::string& text, const std::string& label) {
  const size_t at = text.find(label);
  if (at == std::string::npos) return -1;
  return std::atoll(text.c_str() + at + label.size());
}

TEST_F(LocalizeSim, HostileBusIsCountedAndDoesNotMoveTheEstimate) {
  const std::string raw = (input_dir_ / "office_5m.lcmlog").string();
  const std::string noisy = (dir_ / "hostile.lcmlog").string(), noisy_odo = (dir_ / "hostile_odo.lcmlog").string();
  HostileNoise noise(17);
  int64_t noise_events = 0;
  {
    hmcl::LogReader reader(raw);
    hmcl::LogWriter writer(noisy);
    while (const auto* e = reader.next()) {
      const std::vector<uint8_t> data(static_cast<const uint8_t*>(e->data),
                                      static_cast<const uint8_t*>(e->data) + e->datalen);
      writer.writeRaw(e->channel, e->timestamp, data.data(), static_cast<int>(data.size()));
      if (e->channel == "GROUND_TRUTH") continue;
      for (const auto& [channel, packet] : noise.after(e->channel, data, e->timestamp)) {
        writer.writeRaw(channel, e->timestamp, packet.data(), static_cast<int>(packet.size()));
        ++noise_events;
      }
    }
  }
  ASSERT_GT(noise_events, 10000);
  const Cmd odo = run(std::string(HMCL_ODOMETRY_EXE) + " --config " + kSource + "/config/robots/nao/odometry.yaml --log " +
                      noisy + " --out " + noisy_odo);
  ASSERT_EQ(odo.rc, 0) << odo.output;
  std::printf("hmcl-odometry on the hostile log: %s\n", odo.output.substr(odo.output.rfind("hmcl-odometry:")).c_str());
  EXPECT_GT(numberBefore(odo.output, " undecodable"), 1000);
  for (const char* reason : {" unknown joints", " missing joints", " NaN/inf", " time backwards", " time jumps",
                             " bad IMU", " bad foot contact"})
    EXPECT_GT(numberBefore(odo.output, reason), 0) << reason;

  const std::string init = "--initial-pose " + initialPoseArg(odoLog("office_5m"));
  const std::string clean_out = (dir_ / "hostile_clean_result.lcmlog").string();
  const std::string noisy_out = (dir_ / "hostile_result.lcmlog").string();
  const Cmd clean = localize("nao_laser.yaml", odoLog("office_5m"), clean_out, init);
  ASSERT_EQ(clean.rc, 0) << clean.output;
  const Cmd r = localize("nao_laser.yaml", noisy_odo, noisy_out, init);
  ASSERT_EQ(r.rc, 0) << r.output;
  std::printf("hmcl-localize on the hostile log: %s\n", r.output.substr(r.output.rfind("hmcl-localize:")).c_str());
  const int64_t rejected = numberAfter(r.output, "rejected: ");
  EXPECT_GT(rejected, 1000);
  for (const char* reason : {" undecodable,", " invalid values", " NaN/inf,", " time backwards,", " time jumps,",
                             " scans from the future"})
    EXPECT_GT(numberBefore(r.output, reason), 0) << reason;
  EXPECT_EQ(numberAfter(clean.output, "rejected: "), 0);
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(noisy_out, "LOCALIZATION_STATUS");
  ASSERT_FALSE(status.empty());
  EXPECT_GT(status.back().num_rejected, 1000);
  EXPECT_LE(status.back().num_rejected, rejected);

  // Same estimate as without the noise: compare at the update times both runs have.
  const auto a = estimates(clean_out), b = estimates(noisy_out);
  ASSERT_GT(a.size(), 80u);
  std::map<int64_t, const hmcl::pose_cov_t*> by_time;
  for (const auto& p : a) by_time[p.utime] = &p;
  size_t matched = 0;
  double max_dxy = 0;
  for (const auto& p : b) {
    const auto it = by_time.find(p.utime);
    if (it == by_time.end()) continue;
    ++matched;
    max_dxy = std::max(max_dxy, std::hypot(p.pos[0] - it->second->pos[0], p.pos[1] - it->second->pos[1]));
  }
  std::printf("hostile bus: %lld noise packets, %zu/%zu estimates at the clean run's times, max xy difference %.4f m\n",
              static_cast<long long>(noise_events), matched, a.size(), max_dxy);
  EXPECT_GT(matched, a.size() * 9 / 10);
  EXPECT_LT(max_dxy, 0.05);
  EXPECT_LT(evaluate(noisy_out).max_xy, 0.05 + evaluate(clean_out).max_xy);
}

}  // namespace

// kill -9 and warm start: hmcl-localize with localization.state_file is killed (SIGKILL) part-way
// through the walk; it is restarted 1 s of robot time later (the robot walked on; the log resumes
// there) with the very command line it had, whose --initial-pose is the start of the walk, as
// hmcl-launch would restart it. It must resume from the saved estimate, not from that pose.
namespace resume {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Events of `in` with timestamps after `from`.
void tailOf(const std::string& in, const std::string& out, int64_t from) {
  hmcl::LogReader reader(in);
  hmcl::LogWriter writer(out);
  while (const auto* e = reader.next())
    if (e->timestamp > from) writer.writeRaw(e->channel, e->timestamp, e->data, static_cast<int>(e->datalen));
}

// Ground-truth xy error of the first estimate and the largest one.
std::pair<double, double> firstAndMaxXyError(const std::string& result_log) {
  const auto gt = hmcl::readChannel<hmcl::pose_t>(result_log, "GROUND_TRUTH");
  const auto est = hmcl::readChannel<hmcl::pose_cov_t>(result_log, "POSE_ESTIMATE");
  if (gt.empty() || est.empty()) return {1e9, 1e9};
  double first = -1, max = 0;
  size_t g = 0;
  for (const auto& p : est) {
    while (g + 1 < gt.size() && gt[g + 1].utime <= p.utime) ++g;
    const double xy = std::hypot(p.pos[0] - gt[g].pos[0], p.pos[1] - gt[g].pos[1]);
    if (first < 0) first = xy;
    max = std::max(max, xy);
  }
  return {first, max};
}

}  // namespace resume

TEST_F(LocalizeSim, KilledWithSigkillItResumesFromItsStateFileWithin5cm) {
  const std::string in = odoLog("office_5m");
  const std::string state = (dir_ / "localize.state").string();
  const auto truth = hmcl::readChannel<hmcl::pose_t>(in, "GROUND_TRUTH");
  ASSERT_GT(truth.size(), 100u);
  const int64_t kill_at = truth.front().utime + (truth.back().utime - truth.front().utime) * 2 / 5;
  const std::vector<std::string> argv = {HMCL_LOCALIZE_EXE, "--config", kSource + "/config/localization/nao_laser.yaml",
                                         "--map", map(), "--initial-pose=" + initialPoseArg(in),
                                         "--set", "localization.state_file=" + state, "--log", in, "--out",
                                         (dir_ / "killed.lcmlog").string()};
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open((dir_ / "killed.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  // Kill as soon as the saved estimate is past 40 % of the walk (the file is read as it is replaced).
  std::string why;
  std::optional<hmcl::localization::ResumeState> saved;
  int status = 0;
  bool exited = false;
  while (!exited) {
    saved = hmcl::localization::readResumeState(state, &why);
    ASSERT_TRUE(why.empty()) << why;  // never a partial file
    if (saved && saved->utime >= kill_at) {
      ::kill(pid, SIGKILL);
      break;
    }
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
    ::usleep(1000);
  }
  if (!exited) {
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  }
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the run ended before 40 % of the walk was saved: " << resume::readText((dir_ / "killed.txt").string());
  saved = hmcl::localization::readResumeState(state, &why);
  ASSERT_TRUE(saved) << why;
  EXPECT_FALSE(fs::exists(state + ".tmp") && fs::file_size(state + ".tmp") == 0);

  // The restart: the log goes on 1 s after the last saved estimate; same command line.
  const std::string tail = (dir_ / "after_kill.lcmlog").string();
  resume::tailOf(in, tail, saved->utime + 1'000'000);
  // Each restart gets its own copy of the killed run's state (a run replaces its state file).
  const auto withState = [&](const std::string& name) {
    const std::string copy = (dir_ / name).string();
    fs::copy_file(state, copy, fs::copy_options::overwrite_existing);
    return "--set localization.state_file=" + copy;
  };
  const auto restart = [&](const std::string& out, const std::string& extra) {
    return run(std::string(HMCL_LOCALIZE_EXE) + " --config " + kSource + "/config/localization/nao_laser.yaml --map " +
               map() + " --initial-pose=" + initialPoseArg(in) + " --log " + tail + " --out " + out + " " + extra);
  };
  const std::string resumed_out = (dir_ / "resumed.lcmlog").string();
  const Cmd resumed = restart(resumed_out, withState("resumed.state"));
  ASSERT_EQ(resumed.rc, 0) << resumed.output;
  EXPECT_THAT(resumed.output, ::testing::HasSubstr("hmcl-localize: resumed from " + (dir_ / "resumed.state").string()));
  EXPECT_THAT(resumed.output, ::testing::HasSubstr("; warm start from "));
  // The odometry drift learned before the kill goes on, not from scratch (nao_laser.yaml learns it).
  EXPECT_GT(saved->drift_metres, 1.0);
  EXPECT_LT(saved->drift_correction(0, 0), 0.99);  // the simulated steps are shorter than the odometry says
  EXPECT_THAT(resumed.output, ::testing::HasSubstr("hmcl-localize: resumed the odometry drift learned over"));
  const auto learnedMetres = [](const std::string& output) {
    const size_t at = output.find("; odometry drift learned over ");
    return at == std::string::npos ? -1.0 : std::stod(output.substr(at + 30));
  };
  {  // the same restart from a state without its drift line learns only the walk since
    const std::string copy = (dir_ / "no_drift.state").string();
    hmcl::localization::ResumeState without = *saved;
    without.drift_metres = 0;
    ASSERT_EQ(hmcl::localization::writeResumeState(copy, without), "");
    const Cmd fresh = restart((dir_ / "no_drift.lcmlog").string(), "--set localization.state_file=" + copy);
    ASSERT_EQ(fresh.rc, 0) << fresh.output;
    EXPECT_GT(learnedMetres(fresh.output), 0.5);
    EXPECT_NEAR(learnedMetres(resumed.output), learnedMetres(fresh.output) + saved->drift_metres, 0.3);
  }
  const auto [first, max] = resume::firstAndMaxXyError(resumed_out);
  const auto walked = std::hypot(truth.front().pos[0] - saved->pose.x(), truth.front().pos[1] - saved->pose.y());
  std::printf("killed at utime %lld, %.2f m from the start; after the restart: first estimate %.4f m, max %.4f m off\n",
              static_cast<long long>(saved->utime), walked, first, max);
  EXPECT_GT(walked, 1.0);  // the start pose on the command line is far from where the robot is
  EXPECT_LT(first, 0.05);
  EXPECT_LT(max, 0.05);
  EXPECT_GT(hmcl::readChannel<hmcl::pose_cov_t>(resumed_out, "POSE_ESTIMATE").size(), 40u);

  // Without the state file the same restart starts at the command line's pose, far from the truth.
  const std::string cold_out = (dir_ / "cold.lcmlog").string();
  ASSERT_EQ(restart(cold_out, "").rc, 0);
  EXPECT_GT(resume::firstAndMaxXyError(cold_out).first, 0.5);

  // A state older than localization.resume_max_age is not used (a new session, not a restart).
  const std::string stale_out = (dir_ / "stale.lcmlog").string();
  const Cmd stale = restart(stale_out, withState("stale.state") + " --set localization.resume_max_age=0.5");
  ASSERT_EQ(stale.rc, 0) << stale.output;
  const size_t refused = stale.output.find("not resuming from");
  if (refused != std::string::npos)
    std::printf("%s\n", stale.output.substr(refused, stale.output.find('\n', refused) - refused).c_str());
  EXPECT_THAT(stale.output, ::testing::HasSubstr("not resuming from " + (dir_ / "stale.state").string() +
                                                 ": its estimate is 1."));
  EXPECT_GT(resume::firstAndMaxXyError(stale_out).first, 0.5);
}

// hmcl-odometry restarted (killed, relaunched by hmcl-launch) part-way through the walk: the new
// process starts a new odometry frame (its first pose the identity, step_count from 0) after 1 s of
// robot time without ODOMETRY, while the sensors went on. hmcl-localize must not take the change of
// frame for motion: it reports the restart and follows the new frame on from its estimate.
TEST_F(LocalizeSim, RestartedOdometryIsFollowedOnFromTheEstimateWithin5cm) {
  const std::string raw = (input_dir_ / "office_5m.lcmlog").string(), with_odometry = odoLog("office_5m");
  const auto truth = hmcl::readChannel<hmcl::pose_t>(with_odometry, "GROUND_TRUTH");
  ASSERT_GT(truth.size(), 100u);
  const int64_t stop = truth.front().utime + (truth.back().utime - truth.front().utime) * 2 / 5;
  const int64_t back = stop + 1'000'000;
  // The second hmcl-odometry sees the joint states from `back` on.
  const std::string second_in = (dir_ / "odometry_second_in.lcmlog").string();
  const std::string second_out = (dir_ / "odometry_second_out.lcmlog").string();
  resume::tailOf(raw, second_in, back);
  const Cmd odo = run(std::string(HMCL_ODOMETRY_EXE) + " --config " + kSource + "/config/robots/nao/odometry.yaml --log " +
                      second_in + " --out " + second_out);
  ASSERT_EQ(odo.rc, 0) << odo.output;
  // The bus as lcm-logger would record it: every sensor as before, ODOMETRY of the first process
  // until `stop`, none for 1 s, then the second process's.
  struct Event {
    int64_t t;
    std::string channel;
    std::vector<uint8_t> data;
  };
  std::vector<Event> events;
  const auto collect = [&](const std::string& log, auto keep) {
    hmcl::LogReader reader(log);
    while (const auto* e = reader.next())
      if (keep(e->channel, e->timestamp))
        events.push_back({e->timestamp, e->channel,
                          std::vector<uint8_t>(static_cast<const uint8_t*>(e->data),
                                               static_cast<const uint8_t*>(e->data) + e->datalen)});
  };
  collect(with_odometry, [&](const std::string& c, int64_t t) { return c != "ODOMETRY" || t <= stop; });
  collect(second_out, [](const std::string& c, int64_t) { return c == "ODOMETRY"; });
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  const std::string in = (dir_ / "odometry_restarted.lcmlog").string();
  {
    hmcl::LogWriter writer(in);
    for (const Event& e : events) writer.writeRaw(e.channel, e.t, e.data.data(), static_cast<int>(e.data.size()));
  }
  // The premise: a new frame, step_count from 0 again, far from where the first one had got to.
  const auto odometry = hmcl::readChannel<hmcl::odometry_t>(in, "ODOMETRY");
  const auto first_new = std::find_if(odometry.begin(), odometry.end(), [&](const auto& m) { return m.utime > stop; });
  ASSERT_NE(first_new, odometry.end());
  ASSERT_NE(first_new, odometry.begin());
  const auto& last_old = *std::prev(first_new);
  EXPECT_GT(last_old.step_count, 3);
  EXPECT_EQ(first_new->step_count, 0);
  EXPECT_GT(std::hypot(last_old.pos[0] - first_new->pos[0], last_old.pos[1] - first_new->pos[1]), 1.0);

  const std::string out = (dir_ / "odometry_restarted_result.lcmlog").string();
  const Cmd r = localize("nao_laser.yaml", in, out, "--initial-pose=" + initialPoseArg(in));
  ASSERT_EQ(r.rc, 0) << r.output;
  const size_t said = r.output.find("ODOMETRY restarted");
  EXPECT_NE(said, std::string::npos) << r.output;
  if (said != std::string::npos) std::printf("%s\n", r.output.substr(said, r.output.find('\n', said) - said).c_str());
  EXPECT_THAT(r.output, ::testing::HasSubstr(", 1 odometry restarts"));
  EXPECT_THAT(r.output, ::testing::HasSubstr(" 0 odometry jumps"));
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(out, "LOCALIZATION_STATUS");
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.front().num_odometry_restarts, 0);
  EXPECT_EQ(status.back().num_odometry_restarts, 1);
  // The error after the restart, against the ground truth.
  const auto gt = hmcl::readChannel<hmcl::pose_t>(out, "GROUND_TRUTH");
  double first = -1, max = 0;
  size_t after = 0, g = 0;
  for (const auto& p : hmcl::readChannel<hmcl::pose_cov_t>(out, "POSE_ESTIMATE")) {
    while (g + 1 < gt.size() && gt[g + 1].utime <= p.utime) ++g;
    if (p.utime <= stop) continue;
    const double xy = std::hypot(p.pos[0] - gt[g].pos[0], p.pos[1] - gt[g].pos[1]);
    if (first < 0) first = xy;
    max = std::max(max, xy);
    ++after;
  }
  std::printf("odometry restarted at utime %lld: %zu estimates after, first %.4f m, max %.4f m off\n",
              static_cast<long long>(first_new->utime), after, first, max);
  EXPECT_GT(after, 40u);
  EXPECT_LT(first, 0.05);
  EXPECT_LT(max, 0.05);
}
