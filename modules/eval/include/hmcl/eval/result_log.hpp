// Reading a localization result log (POSE_ESTIMATE, GROUND_TRUTH, ODOMETRY, PARTICLES,
// LOCALIZATION_STATUS) into hmcl-eval's inputs. Undecodable events and poses with NaN/inf or a zero
// quaternion are skipped and counted per channel, never fatal.
#pragma once

#include "hmcl/core/channels.hpp"
#include "hmcl/eval/evaluation.hpp"
#include "hmcl/eval/plots.hpp"
#include "hmcl/eval/trajectory.hpp"

#include <hmcl/localization_status_t.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hmcl::eval {

// Everything hmcl-eval needs from a result log, read in one pass.
struct ResultLog {
  std::vector<StampedPose> estimates, truth, odometry;
  std::vector<double> torso_heights;  // per odometry message
  std::vector<ParticleSnapshot> particles;
  std::vector<hmcl::localization_status_t> status;
  EstimateAnnotations annotations;  // covariances per estimate; the caller names the modes from `status`
  std::map<std::string, int64_t> events_per_channel, decode_errors;
  std::map<std::string, int64_t> invalid;  // decoded, but NaN/inf or a zero quaternion: skipped
};

// Throws hmcl::LogError when the file cannot be opened; warns on stderr about skipped events.
ResultLog readResultLog(const std::string& path, const hmcl::Channels& channels, bool show_progress);

}  // namespace hmcl::eval
