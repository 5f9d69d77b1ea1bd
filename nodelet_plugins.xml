<library path="lib/libvegetation_nav_nodelets">
  <class name="vegetation_nav/Heartbeat" type="vegetation_nav::HeartbeatNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Publishes a std_msgs/Header at a fixed rate: proves the plugin export, the
      devel space and a nodelet manager work (used by the smoke rostest).</description>
  </class>
</library>
