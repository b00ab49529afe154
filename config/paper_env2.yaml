# Section VI of Tekdas & Isler, environment 2: the unit square with two rectangles and a
# triangle, 64 targets and 73 candidate camera positions (the paper had 64 and 70).
#
# Format: see sensor_placement_ros/core/instance.py (SI units, angles in radians).  The
# paper's figures are not available as coordinates; these obstacles are of the kind shown.
# Targets lie on a 0.135 m grid, candidates on a 0.1125 m grid over the free space, both
# plus the square's four corners: 64 and 73 points (square grids over this room could not
# give exactly 70 candidates together with 64 targets); no grid point lies within 0.006 m
# of an obstacle edge.
#
#   y=1 +-------------------------------+
#       |                               |
#       |     +-----+          C        |     A: [0.22, 0.44] x [0.60, 0.80]
#       |     |  A  |        /   \      |     B: [0.35, 0.53] x [0.17, 0.41]
#       |     +-----+      /_______\    |     C: triangle (0.56, 0.6), (0.85, 0.6),
#       |         +----+                |                 (0.76, 0.8)
#       |         | B  |                |
#       |         +----+                |
#   y=0 +-------------------------------+
#      x=0                             x=1
#
# Constraints of the paper's simulations: both cameras see the target, lie within
# D* = 0.4 of it, and the rays meet at an angle in [pi/4, 3 pi/4] (alpha* = pi/4).
# `python3 benchmarks/bench_section_vi.py` compares the ILP with the greedy algorithms on it.
name: paper_section_vi_env2
boundary: [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
obstacles:
  - [[0.22, 0.6], [0.44, 0.6], [0.44, 0.8], [0.22, 0.8]]
  - [[0.35, 0.17], [0.53, 0.17], [0.53, 0.41], [0.35, 0.41]]
  - [[0.56, 0.6], [0.85, 0.6], [0.76, 0.8]]
target_spacing: 0.135
candidate_spacing: 0.1125
include_boundary_vertices: true
model: constrained
max_uncertainty: 0.0
# The paper: "the angle constraint was chosen to be pi/2".  Read as alpha* = pi/2 the
# window [alpha*, pi - alpha*] would hold right angles only, so it is read as a window
# of width pi/2 around the right angle: [pi/4, 3pi/4], alpha* = pi/4 (an interpretation).
min_angle: 0.7853981633974483
max_distance: 0.4
