#pragma once
/// @file The run-time tunable values of every nodelet (cfg/<Nodelet>Reconfigure.cfg) as rows,
/// for `print_config --reconfigure` (the README / docs/ros.md table).
#include <string>
#include <vector>

namespace vegetation_nav {

struct ReconfigurableField {
  std::string nodelet;  ///< as in launch/<nodelet>.launch and the node name
  std::string name, type, value, min, max, doc;
};
std::vector<ReconfigurableField> reconfigurableFields();

}  // namespace vegetation_nav
