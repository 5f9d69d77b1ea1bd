#pragma once
/// @file Message <-> core conversions of the planning stage: nav_msgs/OccupancyGrid <->
/// planning::CostGrid, nav_msgs/Path <-> poses, and the robot's latest pose from tf as a
/// planning::Pose2 (non-blocking), shared by the GlobalPlanner and PathFollower nodelets.
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <tf2/buffer_core.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>
#include <vector>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/cost_grid.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"

namespace vegetation_nav {

/// OccupancyGrid values -> CostGrid (CostGrid::fromOccupancy: negative unknown, >= lethal_value
/// lethal, else min(1, v / full_cost_value)). The map's `cost` layer writes P(v) = 1 as
/// VegetationMapConfig::vegetation_cost_max (80): pass that as full_cost_value. False + *why
/// (out untouched) on a rotated origin (not modelled), a non-finite origin, a size mismatch or
/// a bad resolution.
bool fromMsg(const nav_msgs::OccupancyGrid& msg, planning::CostGrid* out, std::string* why,
             int full_cost_value = 99, int lethal_value = 100);

/// fromMsg() and the CostField prepared from it (the slow part: inflation, components).
/// With margin_m > 0 the grid is first extended by unknown cells so that it holds every point
/// of `hold` (x, y in the grid's frame: robot, goal) and margin_m [m] around them and the map:
/// a goal beyond the map is planned for (no prior map). Null + *why when the message or the
/// model is bad.
std::shared_ptr<const planning::CostField> costFieldFromMsg(
    const nav_msgs::OccupancyGrid& msg, const planning::CostModelConfig& model,
    int full_cost_value, int lethal_value, std::string* why, double margin_m = 0.0,
    const std::vector<std::pair<double, double>>& hold = {});

/// CostGrid -> OccupancyGrid in `frame_id`: unknown -1, lethal `lethal_value`, a cost c
/// round(c * full_cost_value). The inverse of fromMsg for integral values in [0, full] and the
/// sentinels (values between full and lethal saturate to 1 on the way in).
void toMsg(const planning::CostGrid& grid, const std::string& frame_id, const ros::Time& stamp,
           nav_msgs::OccupancyGrid* msg, int full_cost_value = 99, int lethal_value = 100);

/// Poses (x, y, yaw) -> nav_msgs/Path in `frame_id` (z = 0, every pose stamped `stamp`).
void toMsg(const std::vector<planning::Pose2>& path, const std::string& frame_id,
           const ros::Time& stamp, nav_msgs::Path* msg);
/// nav_msgs/Path -> poses (yaw from each orientation; an all-zero quaternion means yaw 0).
/// False + *why on a non-finite position or orientation.
bool fromMsg(const nav_msgs::Path& msg, std::vector<planning::Pose2>* out, std::string* why);

/// Planar pose of a 3D pose / transform: x, y and the yaw of its rotation.
planning::Pose2 toPose2(const geometry_msgs::Pose& pose);
planning::Pose2 toPose2(const geometry_msgs::Transform& t);
/// Yaw [rad] of a quaternion (x, y, z, w); 0 for a zero quaternion.
double yawOf(double x, double y, double z, double w);

/// The newest transform target <- source as a Pose2 (where `source` is in `target`), without
/// waiting: false + *why when tf cannot answer now, or when that transform is older than
/// `max_age_s` at `now` (0 = any age; a stale pose must not steer the robot).
bool latestPose2(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                 const ros::Time& now, double max_age_s, planning::Pose2* out, std::string* why);

/// A PoseStamped (e.g. an rviz goal) as a Pose2 in `target`, through tf at the latest time
/// (an empty frame_id means `target`). False + *why on a non-finite pose or when tf cannot
/// relate the frames now.
bool poseInFrame(const tf2::BufferCore& tf, const std::string& target,
                 const geometry_msgs::PoseStamped& pose, planning::Pose2* out, std::string* why);

}  // namespace vegetation_nav
