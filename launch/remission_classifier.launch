<launch>
  <!-- Vegetation from remission: sweep (PointCloud2 from the SweepAssembler) -> classified
       (the sweep plus a p_vegetation field). See docs/remission.md. Every parameter with its
       default: config/remission_classifier.yaml (`rosrun vegetation_nav print_config
       remission_classifier`); the args below left empty keep it. max_range is also tunable at
       run time (dynamic_reconfigure, cfg/RemissionClassifierReconfigure.cfg). -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/remission_classifier.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="model" default="" doc="Model path prefix (required): PREFIX.model (libsvm) and PREFIX.meta, written by train_remission or evaluate_remission --save"/>
  <arg name="sweep" default="sweep" doc="Input topic: organized sweep cloud (fields x y z remission range incidence beam scan); its frame is kept"/>
  <arg name="classified" default="classified" doc="Output topic: the sweep plus FLOAT32 p_vegetation"/>
  <arg name="max_range" default="" doc="[m] only closer points are classified; others get p = prior (config: 5, the paper's)"/>
  <arg name="prior" default="" doc="p_vegetation of points without evidence: beyond max_range, outside the trained feature box or training coverage, invalid (config: 0.5)"/>
  <arg name="use_coverage" default="" doc="true = points where the training set had no samples (the model's coverage mask) get the prior; false = trust the SVM everywhere in the box (config: true)"/>
  <arg name="use_lut" default="" doc="true = lookup table with trilinear interpolation; false = exact libsvm per point, slow (config: true)"/>
  <arg name="lazy" default="" doc="Subscribe to the sweep only while classified has subscribers (config: true)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="remission_classifier" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/RemissionClassifier $(arg manager) $(arg bond)" output="screen">
    <remap from="sweep" to="$(arg sweep)"/>
    <remap from="classified" to="$(arg classified)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="model" value="$(arg model)" type="str"/>
    <param if="$(eval max_range != '')" name="max_range" value="$(arg max_range)" type="double"/>
    <param if="$(eval prior != '')" name="prior" value="$(arg prior)" type="double"/>
    <param if="$(eval use_lut != '')" name="use_lut" value="$(arg use_lut)" type="bool"/>
    <param if="$(eval use_coverage != '')" name="use_coverage" value="$(arg use_coverage)" type="bool"/>
    <param if="$(eval lazy != '')" name="lazy" value="$(arg lazy)" type="bool"/>
  </node>
</launch>
