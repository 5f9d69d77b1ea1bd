#include "vegetation_nav/ros/nodelet_reconfigure.hpp"

#include "vegetation_nav/GlobalPlannerReconfigureConfig.h"
#include "vegetation_nav/RemissionClassifierReconfigureConfig.h"
#include "vegetation_nav/TraversabilityGridReconfigureConfig.h"
#include "vegetation_nav/VegetationMapReconfigureConfig.h"
#include "vegetation_nav/core/io/config_fields.hpp"

namespace vegetation_nav {
namespace {

template <class DrConfig>
void rows(const std::string& nodelet, std::vector<ReconfigurableField>* out) {
  const dynamic_reconfigure::ConfigDescription& d = DrConfig::__getDescriptionMessage__();
  auto text = [](const dynamic_reconfigure::Config& c, const std::string& name) -> std::string {
    for (const auto& v : c.doubles)
      if (v.name == name) return formatConfigDouble(v.value);
    for (const auto& v : c.ints)
      if (v.name == name) return std::to_string(v.value);
    for (const auto& v : c.bools)
      if (v.name == name) return v.value ? "true" : "false";
    return "";
  };
  for (const auto& g : d.groups)
    for (const auto& p : g.parameters)
      out->push_back({nodelet, p.name, p.type, text(d.dflt, p.name), text(d.min, p.name),
                      text(d.max, p.name), p.description});
}

}  // namespace

std::vector<ReconfigurableField> reconfigurableFields() {
  std::vector<ReconfigurableField> out;
  rows<RemissionClassifierReconfigureConfig>("remission_classifier", &out);
  rows<GlobalPlannerReconfigureConfig>("global_planner", &out);
  rows<TraversabilityGridReconfigureConfig>("traversability_grid", &out);
  rows<VegetationMapReconfigureConfig>("vegetation_map", &out);
  return out;
}

}  // namespace vegetation_nav
