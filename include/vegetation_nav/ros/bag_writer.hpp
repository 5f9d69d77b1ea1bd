#pragma once
/// @file Writing messages to a bag as a latched publisher would have: `rosbag play` then
/// republishes them latched, so a late subscriber (rviz opened after the player) still gets them.
#include <ros/message_traits.h>
#include <ros/time.h>
#include <rosbag/bag.h>

#include <boost/make_shared.hpp>
#include <string>

namespace vegetation_nav {

/// Writes msg on topic at time t with a connection header that says "latching: 1".
template <class M>
void writeLatched(rosbag::Bag* bag, const std::string& topic, const ros::Time& t, const M& msg) {
  // A custom connection header replaces rosbag's own, so it carries the type fields too.
  auto header = boost::make_shared<ros::M_string>();
  (*header)["type"] = ros::message_traits::datatype<M>();
  (*header)["md5sum"] = ros::message_traits::md5sum<M>();
  (*header)["message_definition"] = ros::message_traits::definition<M>();
  (*header)["callerid"] = "/process_bag";
  (*header)["latching"] = "1";
  bag->write(topic, t, msg, header);
}

}  // namespace vegetation_nav
