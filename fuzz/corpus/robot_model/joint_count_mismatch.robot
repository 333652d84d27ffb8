name = KUKA KR 6 R900 sixx
joint_count = 7

base.position_m = 0 0 0
base.rpy_deg = 0 0 0

joint.1.origin_m = 0 0 0.400
joint.1.axis = 0 0 -1
joint.2.origin_m = 0.025 0 0
joint.2.axis = 0 1 0
joint.3.origin_m = 0.455 0 0
joint.3.axis = 0 1 0
joint.4.origin_m = 0 0 0.035
joint.4.axis = -1 0 0
joint.5.origin_m = 0.420 0 0
joint.5.axis = 0 1 0
joint.6.origin_m = 0.080 0 0
joint.6.axis = -1 0 0
tool.offset_m = 0.100 0 0

joint.1.limits_deg = -170 170
joint.2.limits_deg = -190 45
joint.3.limits_deg = -120 156
joint.4.limits_deg = -185 185
joint.5.limits_deg = -120 120
joint.6.limits_deg = -350 350
joint.1.max_speed_deg_s = 360
joint.2.max_speed_deg_s = 300
joint.3.max_speed_deg_s = 360
joint.4.max_speed_deg_s = 381
joint.5.max_speed_deg_s = 388
joint.6.max_speed_deg_s = 615
joint.1.max_accel_deg_s2 = 1500
joint.2.max_accel_deg_s2 = 1500
joint.3.max_accel_deg_s2 = 2000
joint.4.max_accel_deg_s2 = 3000
joint.5.max_accel_deg_s2 = 3000
joint.6.max_accel_deg_s2 = 4000
joint.1.max_decel_deg_s2 = 650
joint.2.max_decel_deg_s2 = 550
joint.3.max_decel_deg_s2 = 650
joint.4.max_decel_deg_s2 = 1000
joint.5.max_decel_deg_s2 = 1000
joint.6.max_decel_deg_s2 = 1500

link.0.radius_m = 0.130
link.1.radius_m = 0.130
link.2.radius_m = 0.100
link.3.radius_m = 0.100
link.4.radius_m = 0.080
link.5.radius_m = 0.070
link.6.radius_m = 0.060

reaction_time_s = 0.030

stop0.time_s    = 0.50 0.49 0.50 0.35 0.36 0.38
stop0.angle_deg = 94 78 94 72 75 124
stop1.time_s    = 0.54 0.53 0.54 0.38 0.39 0.41
stop1.angle_deg = 102 84 102 78 81 134
stop2.time_s    = 0.59 0.58 0.59 0.42 0.42 0.44
stop2.angle_deg = 111 91 111 85 87 145
