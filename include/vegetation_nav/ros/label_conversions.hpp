#pragma once
/// @file Self-supervised labels <-> sensor_msgs/PointCloud2 (the VibrationLabeller's `labels`
/// topic): unorganized, fields x y z range incidence remission label probability, FLOAT32.
#include <sensor_msgs/PointCloud2.h>

#include <string>
#include <vector>

#include "vegetation_nav/core/io/training_set.hpp"

namespace vegetation_nav {

/// Fills *msg with one point per sample (header left to the caller).
void toMsg(const std::vector<TrainingSample>& samples, sensor_msgs::PointCloud2* msg);

/// Reads a labels cloud (fields by name, any order, extra fields ignored); false + *why if a
/// field is missing or not FLOAT32, or a label is not 0/1.
bool fromMsg(const sensor_msgs::PointCloud2& msg, std::vector<TrainingSample>* samples,
             std::string* why = nullptr);

}  // namespace vegetation_nav
