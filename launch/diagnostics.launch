<!-- diagnostic_aggregator over the package's nodes (config/diagnostics.yaml): /diagnostics_agg
     groups the statuses under Simulators, Training and Driving, as rqt_robot_monitor shows them.
     The training, driving and arm launch files include it (diagnostics:=false leaves it out). -->
<launch>
  <node pkg="diagnostic_aggregator" type="aggregator_node" name="diagnostic_aggregator" output="log">
    <rosparam command="load" file="$(find bamddpg)/config/diagnostics.yaml"/>
  </node>
</launch>
