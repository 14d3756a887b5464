# Universal Robots UR5 from Pinocchio's robot collection, example-robot-data (the extra 'arms'): its joint-limited
# URDF (every joint within ±π), its collision meshes as their convex hulls, the SRDF's pairs, and a paddle on the
# flange, since the arm has no hand of its own.
name: ur5
description: Universal Robots UR5, 6 DOF, pushing with a paddle on its flange (example-robot-data)
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_joint_limited_robot.urdf
srdf: package://example-robot-data/robots/ur_description/srdf/ur5_joint_limited_robot.srdf
# The frame held on the push plane: the centre of a 1 x 12 x 20 cm paddle mounted 5 mm out from the flange (tool0),
# the tool axis down; the paddle's broad side (its local x normal) pushes. 20 cm long, it reaches from 2 cm above
# the table to above the tallest shipped object (18 cm), so the wrist passes over objects and a push acts low.
push_frame: {parent: tool0, xyz: [0.0, 0.0, 0.105], up: -z, face: +x, paddle: [0.01, 0.12, 0.2]}
end_effector: push_frame
# The base on the table's own height, 0.25 m behind the table's near edge.
base: [0.0, 0.0, 0.74, 0.0]
# The paddle on the push plane at (0.40, 0.30), its broad side facing +x (found by IK).
ready: [0.4234, -1.4348, 1.9786, -2.1146, -1.5708, 0.0]
workspace: {table_position: [0.475, 0.0], table_size: [0.45, 0.8], table_height: 0.74, push_height: 0.12,
            goal: [0.35, -0.22], goal_radius: 0.1}
# MuJoCo's position servos, one gain for every joint: the stiffness and damping MuJoCo Menagerie gives the UR5e's
# large joints (its joint speed limits are the URDF's, 3.15-3.2 rad/s).
servo: {kp: 2000.0, kv: 400.0}
