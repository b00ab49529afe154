# A camera network: the set of sensors of one placement.

# Frame of every sensor position; stamp = time the placement was computed.
std_msgs/Header header

# The sensors, in the network's own order, the same at every publication of it: a planned
# network's by id (cam_00, cam_01, ...), a surveyed one's as its deployment file lists them.
Sensor[] sensors

# Uncertainty model the placement was planned for: one of the MODEL_* values.
string model
string MODEL_GDOP="gdop"                # d1*d2/|sin(angle)| [m^2] (paper Eq. 1)
string MODEL_RANGE="range"              # 1/|sin(angle)| [-] (paper Eq. 2)
string MODEL_CONSTRAINED="constrained"  # both see, within D*, angle window [m^2] (Sec. IV)

# Worst-case uncertainty U(S, W) achieved over the sampled workspace targets,
# in the unit of the model [gdop, constrained: m^2; range: dimensionless].
float64 max_uncertainty

# Identifies this network (16 hex digits of the SHA-256 of its sensors and frame): the same
# whenever the same network is deployed or reloaded, another one when any sensor id, position
# or noise changes. Ids such as cam_00 are renumbered by every new placement, so a robot that
# caches them gives this in its localize/get_assignment requests and gets
# RESULT_NETWORK_CHANGED, instead of a wrong fix, once the network was replaced.
string network_id
