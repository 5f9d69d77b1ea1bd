#include "vegetation_nav/ros/nodelet_configs.hpp"

#include "vegetation_nav/ros/sim_live.hpp"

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
          describe<GlobalPlannerNodeletConfig>("global_planner"),
          describe<PathFollowerNodeletConfig>("path_follower"),
          describe<TraversabilityGridNodeletConfig>("traversability_grid"),
          describe<VegetationMapNodeletConfig>("vegetation_map"),
          describe<SimLiveConfig>("sim_live")};  // a node, not a nodelet: same parameter policy
}

}  // namespace vegetation_nav
