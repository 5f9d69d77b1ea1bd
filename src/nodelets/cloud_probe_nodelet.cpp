// vegetation_nav/CloudProbe: a test probe. Subscribes to `sweep` as a ConstPtr and publishes
// the address of every message it receives on ~received_ptr (std_msgs/UInt64), so a rostest
// can prove that a cloud passed between nodelets of one manager without serialization.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt64.h>

#include <boost/make_shared.hpp>
#include <cstdint>
#include <pluginlib/class_list_macros.hpp>

namespace vegetation_nav {

class CloudProbeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ptr_pub_ = pnh.advertise<std_msgs::UInt64>("received_ptr", 100);
    sub_ = nh.subscribe("sweep", 10, &CloudProbeNodelet::callback, this);
  }

  void callback(const sensor_msgs::PointCloud2ConstPtr& msg) {
    auto m = boost::make_shared<std_msgs::UInt64>();
    m->data = reinterpret_cast<uintptr_t>(msg.get());
    ptr_pub_.publish(m);
    NODELET_DEBUG("CloudProbe: cloud %ux%u at %p", msg->height, msg->width,
                  static_cast<const void*>(msg.get()));
  }

  ros::Publisher ptr_pub_;
  ros::Subscriber sub_;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::CloudProbeNodelet, nodelet::Nodelet)
