# KUKA KR 6 R900 sixx (KR AGILUS), floor mounted. Format: docs/safety.md "Robot description files".
# Angles in the file are degrees (keys ending _deg); lengths metres; times seconds.
# Zero posture: arm stretched horizontally along +x (A2 = 0 is KUKA's A2 = 0, not the -90 home).
name = KUKA KR 6 R900 sixx
joint_count = 6

# Where the robot base stands in the cell frame. Edit for your cell.
base.position_m = 0 0 0
base.rpy_deg = 0 0 0

# Joint frames: origin offset from the previous frame (m) and rotation axis (KUKA signs).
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
# Tool point past the A6 flange: a 0.10 m gripper. Change with the tool.
tool.offset_m = 0.100 0 0

# Software limits and maximum speeds (KR AGILUS sixx data sheet values, as in issue 3).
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
# Worst-case acceleration while the stop request is in flight (high on purpose: a larger value
# makes the roll-out reach further) and the slowest braking deceleration assumed when stopping
# (low on purpose). Derivation: docs/safety.md.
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

# Capsule radius per link (k = 0: base column to A1 frame ... k = 6: flange to tool point).
# Each capsule contains the link housing with >= 10 mm margin (KR AGILUS dimension drawing).
link.0.radius_m = 0.130
link.1.radius_m = 0.130
link.2.radius_m = 0.100
link.3.radius_m = 0.100
link.4.radius_m = 0.080
link.5.radius_m = 0.070
link.6.radius_m = 0.060

# Controller reaction: safe input seen -> braking starts (KR C4 safety controller + safe
# fieldbus input filter), conservative.
reaction_time_s = 0.030

# Stopping time (s, from the stop request, reaction included) and stopping angle (deg) at 100 %
# speed, 100 % extension, maximum payload, per joint A1..A6, per KUKA stop category. These are
# conservative bounds computed from the decelerations above (docs/safety.md), NOT the
# manufacturer's measured table: replace them with the values from the robot's specification,
# chapter "Stopping distances and stopping times", keeping whichever is larger.
stop0.time_s    = 0.50 0.49 0.50 0.35 0.36 0.38
stop0.angle_deg = 94 78 94 72 75 124
stop1.time_s    = 0.54 0.53 0.54 0.38 0.39 0.41
stop1.angle_deg = 102 84 102 78 81 134
stop2.time_s    = 0.59 0.58 0.59 0.42 0.42 0.44
stop2.angle_deg = 111 91 111 85 87 145

# ISO 10218-1 Annex B stopping data (A1-A3, STOP 0 and 1, at 33/66/100 % speed, payload and
# extension), path relative to this file. The roll-out's braking time is never below it.
stopping_data = kr6r900sixx.stopping
