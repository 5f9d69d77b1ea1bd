<launch>
  <!-- Smallest composition that proves the package's nodelets load: a manager plus the
       heartbeat nodelet. -->
  <arg name="manager" default="vegetation_nav_manager" doc="Name of the nodelet manager."/>
  <arg name="rate" default="10.0" doc="Heartbeat rate [Hz]."/>
  <arg name="bond" default="--no-bond" doc="Pass '' to use bonds (tests use --no-bond: a bond race aborts the manager at teardown)."/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="heartbeat"
        args="load vegetation_nav/Heartbeat $(arg manager) $(arg bond)" output="screen">
    <param name="rate" value="$(arg rate)"/>
  </node>
</launch>
