// What runs behind hmcl's channels, wired as the apps wire it, for the bus harnesses: hmcl-odometry's
// module (hmcl::odometry::makeOdometryModule, the app's own code) and hmcl-localize's input handling
// (its sensor handlers from hmcl::localization_node, the checks of input_checks.hpp, MeasurementSync,
// the config's filter from buildFilter with ray casting on a small synthetic room). ODOMETRY published by the odometry module loops back into the localizer, as it
// does over LCM. Built fresh per input (only the robot model, map and observation models are shared)
// so that every input is reproducible on its own.
#pragma once

#include "harness.hpp"

#include "hmcl/core/bus.hpp"
#include "hmcl/core/channels.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hmcl::fuzz {

class Pipeline {
 public:
  Pipeline();
  ~Pipeline();
  // Channel index (any byte) -> one of the channels below, for mixed-channel inputs.
  const std::string& channelAt(uint8_t index) const;
  // Delivers raw bytes as if received on `channel`.
  void dispatch(const std::string& channel, Bytes bytes);
  // Messages the localizer rejected (all reasons) and the filter updates it made.
  int64_t rejected() const;
  int64_t updates() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Every record of the input on `channel` through a fresh pipeline.
int dispatchRecords(const std::string& channel, const uint8_t* data, size_t size);

}  // namespace hmcl::fuzz
