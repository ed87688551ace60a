#include "eval_log.hpp"

#include "harness.hpp"

#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/eval/evaluation.hpp"
#include "hmcl/eval/result_log.hpp"

#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

namespace hmcl::fuzz {

void evaluateLog(const std::string& path) {
  const Channels& ch = defaultChannels();
  const eval::ResultLog log = eval::readResultLog(path, ch, false);
  if (log.truth.empty() || log.estimates.empty()) return;  // hmcl-eval: "no ... messages" and exit 1
  const eval::Trajectory estimate(log.estimates), truth(log.truth), odometry(log.odometry);
  try {
    eval::evaluate(estimate, truth, odometry, eval::EvaluationParams{});
  } catch (const eval::EvalError&) {  // e.g. no overlap in time: hmcl-eval reports it and exits 1
  }
}

int evaluateRecords(const std::string& channel, const uint8_t* data, size_t size) {
  const Channels& ch = defaultChannels();
  const std::string path = scratchDir() + "/result.lcmlog";
  {
    LogWriter writer(path);
    for (int k = 0; k < 20; ++k) {  // 2 s of a straight walk: truth and an estimate 1 cm beside it
      const int64_t utime = 1000000 + k * 100000;
      pose_t truth{};
      truth.utime = utime;
      truth.pos[0] = 0.01 * k;
      truth.orientation[0] = 1;
      writer.write(ch.ground_truth, utime, truth);
      pose_cov_t estimate{};
      estimate.utime = utime;
      estimate.pos[0] = 0.01 * k;
      estimate.pos[1] = 0.01;
      estimate.orientation[0] = 1;
      writer.write(ch.pose_estimate, utime, estimate);
    }
    int64_t t = 0;
    for (const Bytes& record : splitRecords(data, size))
      writer.writeRaw(channel, t += 1000, record.data, static_cast<int>(record.size));
  }
  evaluateLog(path);
  return 0;
}

}  // namespace hmcl::fuzz
