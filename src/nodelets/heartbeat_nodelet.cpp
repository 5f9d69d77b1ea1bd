// A deliberately trivial nodelet: the smoke rostest loads it to prove that the plugin export,
// the devel space and a nodelet manager work before any real pipeline stage is involved.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/Header.h>

#include <boost/make_shared.hpp>

namespace vegetation_nav {

class HeartbeatNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    double rate = pnh.param("rate", 10.0);
    if (!(rate > 0.0 && rate <= 1000.0)) {
      NODELET_ERROR("~rate must be in (0, 1000] Hz, got %g; using 10 Hz", rate);
      rate = 10.0;
    }
    frame_id_ = pnh.param<std::string>("frame_id", "base_link");
    pub_ = nh.advertise<std_msgs::Header>("heartbeat", 1);
    timer_ = nh.createTimer(ros::Duration(1.0 / rate), &HeartbeatNodelet::tick, this);
  }

  void tick(const ros::TimerEvent&) {
    auto msg = boost::make_shared<std_msgs::Header>();
    msg->seq = seq_++;
    msg->stamp = ros::Time::now();
    msg->frame_id = frame_id_;
    pub_.publish(msg);
  }

  ros::Publisher pub_;
  ros::Timer timer_;
  std::string frame_id_;
  uint32_t seq_ = 0;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::HeartbeatNodelet, nodelet::Nodelet)
