#include "vegetation_nav/ros/nodelet_configs.hpp"

namespace vegetation_nav {
namespace {
template <class Config>
NodeletConfigInfo describe(const std::string& name) {
  Config c;
  ConfigDescriber d;
  c.visit(d);
  return NodeletConfigInfo{name, d.rows(), d.yaml()};
}
}  // namespace

std::vector<NodeletConfigInfo> nodeletConfigs() {
  return {describe<SweepAssemblerNodeletConfig>("sweep_assembler"),
          describe<RemissionClassifierNodeletConfig>("remission_classifier"),
          describe<VibrationLabellerNodeletConfig>("vibration_labeller"),
          describe<VegetationMapNodeletConfig>("vegetation_map")};
}

}  // namespace vegetation_nav
