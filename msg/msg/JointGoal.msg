# A goal or waypoint in joint space, in the request's joint_names order: a point (positions), or
# an axis-aligned box (lower, upper; positions empty). Units: rad for revolute joints, m for
# prismatic ones.
float64[] positions
float64[] lower
float64[] upper
# Zero velocity (and acceleration) of the trajectory at this waypoint; the last goal always stops.
bool stop
