# One segment of a piecewise-Bézier trajectory: q(t) = r((t - t_start) / duration), r a Bézier
# curve of order N = number of control points - 1.
# Time of the segment's start from the trajectory's start, and its length.
builtin_interfaces/Duration t_start
builtin_interfaces/Duration duration
# Number of joints n; control points stored point by point (N + 1 points of n values each).
uint32 dimension
float64[] control_points
# The convex region (subgraph name and index) that contains every control point.
string subgraph
uint32 region
