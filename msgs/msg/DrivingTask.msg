# A driving task of the proving ground: what a procedure asks of the driver for one
# lockstep control period, when a user's own controller drives it
# (``vsim test PROCEDURE VEHICLE --controller CMD``, docs/proving_ground.md).
#
# Published by the proving-ground node on /proving/task, once per control period, after the
# simulator's state of that instant. A controller answers the period with a DriverCommand
# stamped exactly header.stamp (the lockstep rule), once it holds both this task and the
# odometry of the same stamp: that way every run is deterministic.

# stamp: simulation time t_k of the period this task holds for (sim clock; the odometry
#   message of that instant has the same stamp). frame_id: the frame of the path (odom).
std_msgs/Header header

# Index of the run within the procedure (0, 1, ...); each run starts again at t = 0 from
# its own initial state (the simulator is reset), and its first task carries its path.
uint32 run

# The reference line to follow, m, in the odom frame (REP 105; poses about 0.5 m apart,
# each oriented along the line, + yaw counter-clockwise). Sent with the first task of a
# run only (the period at t = 0); empty in the others: keep the last non-empty one.
nav_msgs/Path path

# Target speed, m/s, >= 0, along the vehicle's heading.
float64 target_speed

# True: throttle and brake released (coast in gear), e.g. ISO 3888-2 from the entry of
# lane 1 on. The steering task goes on.
bool pedals_released

# The gear the procedure's own driver holds in this run (1..n forward); 0: the controller
# chooses. The simulator is reset in this gear at the run's initial speed.
int8 gear
