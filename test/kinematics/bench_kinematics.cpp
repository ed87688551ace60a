// Time of forward kinematics over one 6-joint Nao leg chain (target: <= 2 us).
#include "hmcl/kinematics/robot_model.hpp"

#include <benchmark/benchmark.h>

namespace {

const std::string kNaoUrdf = std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/nao.urdf";

void BM_LegChainFastPath(benchmark::State& state) {
  const auto model = hmcl::kinematics::RobotModel::fromUrdfFile(kNaoUrdf);
  const auto chain = model.chain("l_sole", "torso");
  double q[6] = {-0.1, 0.05, -0.4, 0.8, -0.4, -0.05};
  for (auto _ : state) {
    q[0] += 1e-9;  // a new input every time, so nothing is hoisted out of the loop
    benchmark::DoNotOptimize(chain.pose(q));
  }
}
BENCHMARK(BM_LegChainFastPath);

void BM_LegChainByName(benchmark::State& state) {
  const auto model = hmcl::kinematics::RobotModel::fromUrdfFile(kNaoUrdf);
  const auto chain = model.chain("l_sole", "torso");
  hmcl::kinematics::JointPositions q;
  for (const auto& name : model.movableJointNames()) q[name] = 0.1;
  for (auto _ : state) benchmark::DoNotOptimize(chain.pose(q));
}
BENCHMARK(BM_LegChainByName);

}  // namespace

BENCHMARK_MAIN();
