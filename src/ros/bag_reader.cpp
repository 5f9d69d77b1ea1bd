#include "vegetation_nav/ros/bag_reader.hpp"

#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <chrono>

namespace vegetation_nav {

bool BagReader::open(const std::string& path, double tf_cache_s, std::string* err) {
  try {
    bag_.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    if (err) *err = "cannot open " + path + ": " + e.what();
    return false;
  }
  rosbag::View all(bag_);
  begin_ = all.getBeginTime().toSec();
  end_ = all.getEndTime().toSec();
  for (const rosbag::ConnectionInfo* c : all.getConnections())
    if (c->datatype.empty()) untyped_.push_back(c->topic);
  tf_ = std::make_unique<tf2::BufferCore>(ros::Duration(std::max(1.0, tf_cache_s)));
  return true;
}

void BagReader::on(const std::string& topic, Handler handler) {
  handlers_[strip(topic)] = std::move(handler);
}

void BagReader::addTf(const rosbag::MessageInstance& mi) {
  auto m = mi.instantiate<tf2_msgs::TFMessage>();
  if (!m && mi.getDataType().empty()) {
    // An untyped connection (a custom connection header without type/md5): the bytes are
    // still a TFMessage; deserialize them directly rather than lose the static tree.
    try {
      std::vector<uint8_t> buf(mi.size());
      ros::serialization::OStream os(buf.data(), uint32_t(buf.size()));
      mi.write(os);
      auto raw = boost::make_shared<tf2_msgs::TFMessage>();
      ros::serialization::IStream is(buf.data(), uint32_t(buf.size()));
      ros::serialization::deserialize(is, *raw);
      m = raw;
    } catch (const std::exception&) {
    }
  }
  if (!m) {
    ++tf_rejected_;
    return;
  }
  const bool is_static = strip(mi.getTopic()) == "tf_static";
  for (const auto& t : m->transforms) {
    ++tf_transforms_;
    try {
      if (!tf_->setTransform(t, "bag", is_static)) ++tf_rejected_;
    } catch (const std::exception&) {
      ++tf_rejected_;
    }
  }
}

bool BagReader::loadTf(std::string* err) {
  try {
    for (const rosbag::MessageInstance& mi :
         rosbag::View(bag_, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"})))
      addTf(mi);
  } catch (const std::exception& e) {
    if (err) *err = std::string("bag read error: ") + e.what();
    return false;
  }
  return true;
}

bool BagReader::play(const Progress& progress, std::string* err) {
  auto last = std::chrono::steady_clock::now();
  try {
    for (const rosbag::MessageInstance& mi : rosbag::View(bag_)) {
      const std::string topic = strip(mi.getTopic());
      if (topic == "tf" || topic == "tf_static") {
        addTf(mi);
      } else {
        auto it = handlers_.find(topic);
        if (it != handlers_.end()) it->second(mi);
      }
      if (after_each_) after_each_();
      if (progress) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last > std::chrono::milliseconds(250)) {
          last = now;
          progress(mi.getTime().toSec() - begin_, end_ - begin_);
        }
      }
    }
  } catch (const std::exception& e) {
    if (err) *err = std::string("bag read error: ") + e.what();
    return false;
  }
  if (progress) progress(end_ - begin_, end_ - begin_);
  return true;
}

}  // namespace vegetation_nav
