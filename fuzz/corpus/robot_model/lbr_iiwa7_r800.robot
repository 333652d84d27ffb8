# KUKA LBR iiwa 7 R800, floor mounted. Format: docs/safety.md "Robot description files".
# DH lengths d1 0.340, d3 0.400, d5 0.400, d7 0.126 m with alternating +-90 deg twists; written
# here as a chain of offsets with the arm pointing straight up at the zero posture. The DH
# offsets d1, d3, d5 are split in two halves so that A1/A3/A5 get a frame of their own.
name = KUKA LBR iiwa 7 R800
joint_count = 7

base.position_m = 0 0 0
base.rpy_deg = 0 0 0

joint.1.origin_m = 0 0 0.170
joint.1.axis = 0 0 1
joint.2.origin_m = 0 0 0.170
joint.2.axis = 0 1 0
joint.3.origin_m = 0 0 0.200
joint.3.axis = 0 0 1
joint.4.origin_m = 0 0 0.200
joint.4.axis = 0 -1 0
joint.5.origin_m = 0 0 0.200
joint.5.axis = 0 0 1
joint.6.origin_m = 0 0 0.200
joint.6.axis = 0 1 0
joint.7.origin_m = 0 0 0.063
joint.7.axis = 0 0 1
# Flange 0.063 m past the A7 frame (d7 = 0.126) plus a 0.10 m gripper.
tool.offset_m = 0 0 0.163

# LBR iiwa 7 R800 data sheet: axis ranges and maximum speeds.
joint.1.limits_deg = -170 170
joint.2.limits_deg = -120 120
joint.3.limits_deg = -170 170
joint.4.limits_deg = -120 120
joint.5.limits_deg = -170 170
joint.6.limits_deg = -120 120
joint.7.limits_deg = -175 175
joint.1.max_speed_deg_s = 98
joint.2.max_speed_deg_s = 98
joint.3.max_speed_deg_s = 100
joint.4.max_speed_deg_s = 130
joint.5.max_speed_deg_s = 140
joint.6.max_speed_deg_s = 180
joint.7.max_speed_deg_s = 180
joint.1.max_accel_deg_s2 = 500
joint.2.max_accel_deg_s2 = 500
joint.3.max_accel_deg_s2 = 500
joint.4.max_accel_deg_s2 = 700
joint.5.max_accel_deg_s2 = 700
joint.6.max_accel_deg_s2 = 900
joint.7.max_accel_deg_s2 = 900
joint.1.max_decel_deg_s2 = 300
joint.2.max_decel_deg_s2 = 300
joint.3.max_decel_deg_s2 = 300
joint.4.max_decel_deg_s2 = 400
joint.5.max_decel_deg_s2 = 400
joint.6.max_decel_deg_s2 = 500
joint.7.max_decel_deg_s2 = 500

# Capsules contain the housings (link diameter about 0.15 m) with margin.
link.0.radius_m = 0.100
link.1.radius_m = 0.090
link.2.radius_m = 0.090
link.3.radius_m = 0.090
link.4.radius_m = 0.090
link.5.radius_m = 0.080
link.6.radius_m = 0.075
link.7.radius_m = 0.060

reaction_time_s = 0.030

# Conservative bounds from the decelerations above (docs/safety.md), not KUKA's measured
# table; replace with the robot's specification values where larger.
stop0.time_s    = 0.31 0.31 0.31 0.31 0.33 0.33 0.33
stop0.angle_deg = 17 17 17 22 25 33 33
stop1.time_s    = 0.33 0.33 0.34 0.33 0.35 0.36 0.36
stop1.angle_deg = 18 18 19 24 27 35 35
stop2.time_s    = 0.36 0.36 0.37 0.36 0.38 0.39 0.39
stop2.angle_deg = 19 19 20 26 29 38 38
