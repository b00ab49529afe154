# Parameters of placement_node (sensor_placement_ros), with their defaults.
#
#   ros2 run sensor_placement_ros placement_node --ros-args \
#     --params-file $(ros2 pkg prefix sensor_placement_ros)/share/sensor_placement_ros/config/placement_node.yaml
#
# Units: SI, angles in radians.  Every value can be changed at run time with
# `ros2 param set /placement_node <name> <value>` except workspace_file, deployment_file,
# publish_tf and camera_frame_prefix (read at start-up); out-of-range values are refused
# with a reason.  In this file (at start-up) whole numbers are fine for the doubles
# (5 = 5.0); `ros2 param set` needs the double itself (5.0).  A value refused at start-up
# leaves the default in use and is reported as an ERROR (log and /diagnostics).  Zero /
# empty fields of a ComputePlacement request take these values (see the README, "ROS API").
# The key `/**` applies these values whatever the node's namespace (one node per floor);
# a key `placement_node:` would match only the node in the root namespace.
/**:
  ros__parameters:
    # Frame of computed placements when a request leaves header.frame_id empty. Default: map
    frame_id: map
    # Default uncertainty model: gdop | range | constrained. Default: constrained
    model: constrained
    # Default U* [gdop: m^2, range: -, at least 1]; 0.0 = none (constrained only). Default: 0.0
    max_uncertainty: 0.0
    # Default alpha* [rad], in [0, pi/2); valid pairs see the target at an angle in
    # [min_angle, pi - min_angle]; 0.0 = no constraint. Default: 0.5235987755982988 (30 deg)
    min_angle: 0.5235987755982988
    # Default D* [m]: maximum sensor-to-target distance; 0.0 = unlimited. Default: 8.0
    max_distance: 8.0
    # Grid spacing of generated targets [m] when a request gives none. Default: 1.0
    target_spacing: 1.0
    # Grid spacing of generated candidate positions [m] when a request gives none. Default: 2.0
    candidate_spacing: 2.0
    # Default algorithm: auto | exact | greedy | constant_factor. Default: auto
    algorithm: auto
    # ILP back-end of exact/auto: auto or an installed one (highs, cbc, ...). Default: auto
    solver: auto
    # Default solver time limit [s], 0.01 to 86400. Default: 30.0
    time_limit: 30.0
    # Threads of the exact tree search, 0..64; 0 = auto: the cores the solver process may
    # use, at most 2, from 150 candidates up (that process is niced). Default: 0
    solver_threads: 0
    # 1-sigma bearing noise [rad] given to the cameras of each network computed from now on;
    # a deployed network keeps its cameras' own values, which localize uses when a request
    # gives none. Default: 0.01
    bearing_stddev: 0.01
    # Size limits; larger requests get RESULT_TOO_LARGE with the size and the limit.
    # Targets [count]. Default: 20000
    max_targets: 20000
    # Candidate positions [count]. Default: 5000
    max_candidates: 5000
    # Targets x candidates [count]. Default: 40000000
    max_pairs: 40000000
    # Vertices of the boundary and all obstacles together [count]. Default: 2000
    max_vertices: 2000
    # With more than 2 bearings: all (weighted least squares over all of them) | best_pair
    # (the fix of the best pair among the measuring sensors). Default: all
    localize_mode: all
    # Period of the node's statuses (network, planner, queries, parameters) on /diagnostics
    # [s]; they are also published at once when the network or the planner changes;
    # 0.0 = none, else at least 0.1.
    # Default: 1.0
    diagnostics_period: 1.0
    # How far a fix may lie outside the free space or behind a wall before localize refuses
    # it [standard deviations of the fix, major axis], and a bearing outside a directional
    # camera's view [bearing standard deviations]. Default: 3.0
    workspace_tolerance: 3.0
    # With more than 2 bearings, localize refuses a fix whose bearing residuals fail the
    # chi-square test at this level (RESULT_INCONSISTENT_BEARINGS, naming from 4 bearings on
    # the most suspect one); 0 = no test. Default: 0.001
    consistency_p_value: 0.001
    # Instance file (YAML/JSON) computed and deployed at start-up, unless deployment_file
    # already holds a network computed from the same content; '' = none. Default: ''
    workspace_file: ''
    # Where the deployed network is persisted (atomic JSON plus a .bak copy) and reloaded
    # from at start-up; '' = no persistence.
    # Default (when not set here): $ROS_HOME/sensor_placement/<namespace__>placement_node.json
    # (ROS_HOME defaults to ~/.ros), so nodes in different namespaces never share a file.
    # deployment_file: ~/.ros/sensor_placement/placement_node.json
    # Publish every deployed camera as a static transform on /tf_static (network frame ->
    # camera_frame_prefix + sensor id; read at start-up only). Default: true
    publish_tf: true
    # Prefix of the camera frames on /tf_static (read at start-up only).
    # Default (when not set here): the node's namespace + '/' ('floor1/cam_00' in /floor1),
    # '' at the root namespace ('cam_00'), so floors never publish the same frame.
    # camera_frame_prefix: ''
