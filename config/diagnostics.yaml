# diagnostic_aggregator's analyzers for the package's nodes (launch/diagnostics.launch): the
# statuses on /diagnostics grouped by what they watch, for rqt_robot_monitor and /diagnostics_agg.
# A group whose node stops publishing goes stale after `timeout` seconds (the nodes publish at 1 Hz).
analyzers:
  simulators:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Simulators
    contains: ['SCR link', 'Simulator']   # torcs_bridge_node per environment, arm_sim_node
    timeout: 5.0
  training:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Training
    contains: ['Training']                # trainer_node
    timeout: 5.0
  driving:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Driving
    contains: ['Inference']               # torcs_inference_node, inference_node
    timeout: 5.0
