// A term defined outside the library: one class, one registration call, one line of config.
// The "beacon" term scores a measured range to a radio beacon at a known position (it arrives
// in Measurement::extra, as a term the library does not know would get its data).
#include "hmcl/localization/filter_setup.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace hmcl::localization;

class BeaconTerm : public ObservationTerm {
 public:
  BeaconTerm(Eigen::Vector2d beacon, double sigma) : beacon_(beacon), sigma_(sigma) {}
  std::string name() const override { return "beacon"; }
  bool applies(const Measurement& m) const override { return m.extra.count("beacon_range") > 0; }
  void logLikelihoods(const ParticleSet& particles, size_t begin, size_t end, const Measurement& m, TermScratch&,
                      double* out) const override {
    const double measured = std::any_cast<double>(m.extra.at("beacon_range"));
    for (size_t i = begin; i < end; ++i) {
      const double e = (particles.pose(i).position.head<2>() - beacon_).norm() - measured;
      out[i - begin] = -0.5 * e * e / (sigma_ * sigma_);
    }
  }

 private:
  Eigen::Vector2d beacon_;
  double sigma_;
};

TEST(CustomTerm, RegisteredOutsideTheLibraryAndConfiguredInTheList) {
  registerObservationTerm("beacon", [](const hmcl::Config& item, TermBuildContext&) {
    const std::vector<double> at = item.getVector("position", 2);
    return std::make_unique<BeaconTerm>(Eigen::Vector2d(at[0], at[1]), item.getInRange<double>("sigma", 1e-4, 100.0));
  });
  EXPECT_THROW(registerObservationTerm("beacon", nullptr), std::invalid_argument);
  const auto types = observationTermTypes();
  EXPECT_NE(std::find(types.begin(), types.end(), "beacon"), types.end());

  const hmcl::Config config = hmcl::Config::fromString(
      "filter: {num_particles: 2000, threads: 2, seed: 3, recovery: false, update: {every_n: 1}}\n"
      "observation:\n"
      "  - {type: beacon, position: [3.0, 0.0], sigma: 0.05}\n");
  const FilterSetup setup = buildFilter(config, nullptr);  // no term needs a map
  config.requireAllKeysUsed();
  ASSERT_EQ(setup.terms.size(), 1u);
  auto localizer = setup.makeLocalizer();
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << 1.0, 1.0, 1e-4, 1e-4, 1e-4, 1e-2;
  localizer->initializeGaussian(mrpt::poses::CPose3D(0, 0, 0.3, 0, 0, 0), cov);
  Measurement m;
  m.extra["beacon_range"] = 2.0;  // the robot is 2 m from the beacon: on a circle around (3, 0)
  const auto report = localizer->update(m);
  ASSERT_TRUE(report);
  ASSERT_EQ(report->terms.size(), 1u);
  EXPECT_EQ(report->terms[0].name, "beacon");
  EXPECT_TRUE(report->terms[0].applied);
  double mean_error = 0;
  const std::vector<double>& w = localizer->particles().normalizedWeights();
  for (size_t i = 0; i < w.size(); ++i)
    mean_error += w[i] * std::abs((localizer->particles().pose(i).position.head<2>() - Eigen::Vector2d(3, 0)).norm() - 2.0);
  EXPECT_LT(mean_error, 0.1);  // the prior spread is 1 m: the weights come from the beacon term

  // A misspelt key in a list item is reported with its file, line and full key.
  const hmcl::Config misspelt = hmcl::Config::fromString(
      "observation:\n  - {type: beacon, position: [3.0, 0.0], sigma: 0.05, colour: red}\n", "beacon.yaml");
  buildFilter(misspelt, nullptr);
  try {
    misspelt.requireAllKeysUsed();
    ADD_FAILURE() << "no error for observation.0.colour";
  } catch (const hmcl::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("beacon.yaml:2: observation.0.colour"));
  }

  // A measurement without the beacon's data skips the term (and says so).
  const auto without = localizer->update(Measurement{});
  ASSERT_TRUE(without);
  EXPECT_FALSE(without->terms[0].applied);
}

}  // namespace
