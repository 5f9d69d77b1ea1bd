<launch>
  <!-- Bring-up of the sensor head on a real robot (or a bag of one): the URDF of the head and
       robot_state_publisher, which turns the pan-tilt unit's joint_states ("tilt_joint") into
       tf base_link -> tilt_link -> laser. The laser and base drivers are the robot's own; see
       docs/robot.md for the LMS291 driver settings (remission/intensity on). A bag of only the
       driver topics (no /tf): odom_tf:=true, and map_odom_tf:=true without localization. -->
  <arg name="platform" default="pioneer2at_nodding"
       doc="Sensor head: urdf/PLATFORM.urdf, one of pioneer2at_nodding (Wurm's Pioneer 2AT, nodding +50..-30 deg), powerbot_fixed (Wurm's Powerbot, head at -20 deg), pioneer_at_fixed (Hata-Wolf, -10 deg)"/>
  <arg name="fixed_tilt" default=""
       doc="[rad] For a head whose pan-tilt unit publishes no joint_states: the fixed tilt (positive up, e.g. -0.3491 for -20 deg), published as tilt_link -> laser; empty = joint_states come from the pan-tilt driver"/>
  <arg name="joint_states" default="joint_states" doc="Topic of the pan-tilt unit's sensor_msgs/JointState"/>
  <arg name="publish_frequency" default="100.0" doc="[Hz] robot_state_publisher rate for the moving joint"/>
  <arg name="odom_tf" default="false"
       doc="true = broadcast tf odom -> base_link from the odom topic (OdometryTf nodelet): for a bag of only the driver topics or a base driver with its tf off; false = the base driver (p2os, RosAria) broadcasts it"/>
  <arg name="odom" default="odom" doc="Topic of the base's nav_msgs/Odometry (read with odom_tf:=true)"/>
  <arg name="map_odom_tf" default="false"
       doc="true = a static identity map -> odom, for a robot without localization (the map is then built in odometry and drifts with it); false = a localization (amcl, a SLAM) publishes map -> odom"/>

  <param name="robot_description" textfile="$(find vegetation_nav)/urdf/$(arg platform).urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"
        if="$(eval fixed_tilt == '')">
    <remap from="joint_states" to="$(arg joint_states)"/>
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
  </node>
  <!-- No joint_states: the fixed mounts from the URDF plus the head's fixed tilt. The laser
       frame is tilt_link turned about y by -tilt (a positive tilt looks up). -->
  <group if="$(eval fixed_tilt != '')">
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <remap from="joint_states" to="robot_state_publisher/unused_joint_states"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="fixed_tilt_publisher" args="standalone vegetation_nav/StaticTransform">
      <param name="parent_frame" value="tilt_link"/>
      <param name="child_frame" value="laser"/>
      <param name="pitch" value="$(eval -float(fixed_tilt))" type="double"/>
    </node>
  </group>

  <node if="$(arg odom_tf)" pkg="nodelet" type="nodelet" name="odometry_tf"
        args="standalone vegetation_nav/OdometryTf">
    <remap from="odom" to="$(arg odom)"/>
  </node>
  <node if="$(arg map_odom_tf)" pkg="nodelet" type="nodelet" name="map_odom_publisher"
        args="standalone vegetation_nav/StaticTransform">
    <param name="parent_frame" value="map"/>
    <param name="child_frame" value="odom"/>
  </node>
</launch>
