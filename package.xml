<?xml version="1.0"?>
<package format="3">
  <name>vegetation_nav</name>
  <version>0.1.0</version>
  <description>
    Low-vegetation detection from a tilting 2D laser (SICK LMS291 remission, range and incidence
    angle), self-supervised by an IMU vibration classifier, mapped into an OctoMap-backed
    vegetation layer and used by an OMPL planner that prefers streets over grass. Includes a
    simulated campus with ground truth.
  </description>
  <maintainer email="maintainers@vegetation-nav.invalid">vegetation_nav maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>message_filters</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosbag</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_srvs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>eigen</depend>
  <!-- rosdep keys: libsvm-dev and libfftw3 are in ros/rosdistro rosdep/base.yaml; octomap and
       ompl resolve to the ROS packages on Noetic (Debian here: liboctomap-dev, libompl-dev,
       installed by scripts/install-deps). -->
  <depend>octomap</depend>
  <depend>ompl</depend>
  <depend>libsvm-dev</depend>
  <depend>libfftw3</depend>

  <exec_depend>rviz</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
