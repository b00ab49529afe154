# Section VI of Tekdas & Isler, environment 1: the unit square with two rectangular obstacles,
# 68 targets and 84 candidate camera positions (the paper's counts).
#
# Format: see sensor_placement_ros/core/instance.py (SI units, angles in radians).  The
# paper's figures are not available as coordinates; these obstacles are of the kind shown
# (a few rectangles inside the square, away from the walls).  Targets lie on a 0.12 m grid,
# candidates on a 0.105 m grid over the free space, both plus the square's four corners,
# which gives exactly 68 and 84 points; no grid point lies within 0.01 m of an obstacle edge.
#
#   y=1 +-------------------------------+
#       |                               |
#       |                  +---+        |
#       |  +---------+     | B |        |     A: [0.12, 0.47] x [0.25, 0.59]
#       |  |    A    |     |   |        |     B: [0.61, 0.78] x [0.32, 0.75]
#       |  |         |     +---+        |
#       |  +---------+                  |
#       |                               |
#   y=0 +-------------------------------+
#      x=0                             x=1
#
# Constraints of the paper's simulations: both cameras see the target, lie within
# D* = 0.4 of it, and the rays meet at an angle in [pi/4, 3 pi/4] (alpha* = pi/4).
# `python3 benchmarks/bench_section_vi.py` compares the ILP with the greedy algorithms on it.
name: paper_section_vi_env1
boundary: [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
obstacles:
  - [[0.12, 0.25], [0.47, 0.25], [0.47, 0.59], [0.12, 0.59]]
  - [[0.61, 0.32], [0.78, 0.32], [0.78, 0.75], [0.61, 0.75]]
target_spacing: 0.12
candidate_spacing: 0.105
include_boundary_vertices: true
model: constrained
max_uncertainty: 0.0
# The paper: "the angle constraint was chosen to be pi/2".  Read as alpha* = pi/2 the
# window [alpha*, pi - alpha*] would hold right angles only, so it is read as a window
# of width pi/2 around the right angle: [pi/4, 3pi/4], alpha* = pi/4 (an interpretation).
min_angle: 0.7853981633974483
max_distance: 0.4
