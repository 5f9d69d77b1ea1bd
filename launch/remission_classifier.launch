<launch>
  <!-- Vegetation from remission: sweep (PointCloud2 from the SweepAssembler) -> classified
       (the sweep plus a p_vegetation field). See docs/remission.md. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="model" default="" doc="Model path prefix (required): PREFIX.model (libsvm) and PREFIX.meta, written by train_remission or evaluate_remission --save"/>
  <arg name="sweep" default="sweep" doc="Input topic: organized sweep cloud (fields x y z remission range incidence beam scan)"/>
  <arg name="classified" default="classified" doc="Output topic: the sweep plus FLOAT32 p_vegetation"/>
  <arg name="max_range" default="5.0" doc="[m] only closer points are classified (paper: 5.0 m); others get p = prior"/>
  <arg name="prior" default="0.5" doc="p_vegetation of points without evidence (beyond max_range, outside the trained feature box or training coverage, invalid)"/>
  <arg name="use_coverage" default="true" doc="true = points where the training set had no samples (the model's coverage mask) get the prior; false = trust the SVM everywhere in the box"/>
  <arg name="use_lut" default="true" doc="true = lookup table with trilinear interpolation; false = exact libsvm per point (slow)"/>
  <arg name="lazy" default="true" doc="Subscribe to the sweep only while classified has subscribers"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="remission_classifier"
        args="$(arg _mode) vegetation_nav/RemissionClassifier $(arg manager) $(arg bond)" output="screen">
    <remap from="sweep" to="$(arg sweep)"/>
    <remap from="classified" to="$(arg classified)"/>
    <param name="model" value="$(arg model)"/>
    <param name="max_range" value="$(arg max_range)"/>
    <param name="prior" value="$(arg prior)"/>
    <param name="use_lut" value="$(arg use_lut)"/>
    <param name="use_coverage" value="$(arg use_coverage)"/>
    <param name="lazy" value="$(arg lazy)"/>
  </node>
</launch>
