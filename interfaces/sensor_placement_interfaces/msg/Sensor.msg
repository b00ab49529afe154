# One bearing sensor (camera) of a placement.
#
# The position is expressed in the frame of the enclosing SensorArray's header;
# angles are measured counter-clockwise from that frame's x axis.

# Stable identifier, unique within a SensorArray, e.g. "cam_07".
string id

# Sensor (optical centre) position [m]; planning is 2D: z is always 0.
geometry_msgs/Point position

# Direction of the optical axis from the frame's x axis [rad]; NaN = omnidirectional.
float64 heading

# Full horizontal field of view, centred on heading [rad]; 2*pi = omnidirectional.
float64 field_of_view

# Maximum sensing range [m]; MAX_RANGE_UNLIMITED (0) = unlimited.
float64 max_range
float64 MAX_RANGE_UNLIMITED=0.0  # max_range of a sensor without a range limit

# Standard deviation (1-sigma) of one bearing measurement [rad].
float64 bearing_stddev
