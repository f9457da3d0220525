"""The ROS 2 layer: the only part of ``vehicle_sim`` that imports rclpy.

The simulator node
  ``sim_node`` (a thin adapter over ``vehicle_sim.sim.session``), with ``sim_params``
  (its parameters), ``sim_publish``, ``sim_layouts`` and ``sim_sender`` (publishing, CDR
  templates, the GIL-free sender thread), ``sim_loops`` (realtime, fast and lockstep
  pacing), ``sim_resume`` (the resume gate), ``sim_diagnostics``, ``command_interfaces``
  (Ackermann and Twist commands), ``robot_description``, ``foxglove_bridge`` and
  ``param_overrides``; ``fleet_node`` (several vehicles on one clock) and ``container``
  (controllers composed into the simulator's process).
Recording and replay
  ``recorder`` (the recorder node), ``sim_parameters`` (the simulator's parameters for a
  recording's metadata), ``serialization``, ``player`` (``vsim play``), ``live_view``.
Around the nodes
  ``graph`` (``vsim launch``'s own participant), ``proving_backend`` (the proving ground
  through the graph), ``sweep_graph`` (a sweep's run with a user's controller),
  ``bench_transport`` (the benchmark's transport floor), ``harness`` and ``isolation``
  (the ROS test harness, a domain per test), ``smoke_listener`` (transport smoke test),
  ``util`` (signal-safe spinning and teardown, service calls asked again when their
  answer is lost).
"""
