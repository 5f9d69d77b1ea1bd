#include "vegetation_nav/ros/tf_wait_queue.hpp"

#include <cmath>

namespace vegetation_nav {

bool TfWaitQueueConfig::validate(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (tfFrameId(target_frame).empty()) return fail("target frame must not be empty");
  if (max_size < 1) return fail("tf queue size must be >= 1");
  if (!(wait_s >= 0.0 && wait_s < 3600.0)) return fail("tf wait must be in [0, 3600) s");
  return true;
}

}  // namespace vegetation_nav
