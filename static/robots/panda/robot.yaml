# Franka Emika Panda from Pinocchio's robot collection, example-robot-data (the extra 'arms'), used as it is:
# its primitive collision model (spheres and cylinders), the SRDF's pairs, and a paddle held in its fingers.
name: panda
description: Franka Emika Panda, 7 DOF, pushing with a paddle held in its fingers (example-robot-data)
urdf: package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf
locked_joints: {panda_finger_joint1: 0.005, panda_finger_joint2: 0.005}
srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
# The frame held on the push plane: the centre of a 1 x 12 x 20 cm paddle gripped between the fingertips (the
# fingers closed on its 1 cm), which hangs 20 cm below them, the tool axis down; its broad side (its local x normal)
# pushes. With the hand itself pushing, its spheres met the 18 cm box above the height it tips at, and MuJoCo
# tipped it (closed loop 0 of 4 on high_clutter); the paddle keeps the hand above the objects and the push low.
push_frame: {parent: panda_hand, xyz: [0.0, 0.0, 0.2], up: -z, face: +x, paddle: [0.01, 0.12, 0.2]}
end_effector: push_frame
# The base on the table's own height, 0.3 m behind the table's near edge (scenes/panda_*.yaml).
base: [0.0, 0.0, 0.74, 0.0]
# The paddle on the push plane 12 cm above the table at (0.40, 0.30), its broad side facing +x (found by IK).
ready: [0.248403, 0.015913, 0.395164, -2.364603, -0.008869, 2.379274, 1.565239]
# Where generated scenes put the table and the goal region: the hand reaches every point of this table on the push
# plane (0.81 m from the base at its far corners; the reach on the plane ends near 0.8-0.85 m).
workspace: {table_position: [0.475, 0.0], table_size: [0.45, 0.8], table_height: 0.74, push_height: 0.12,
            goal: [0.35, -0.22], goal_radius: 0.1}
# MuJoCo's position servos, one gain for every joint: the stiffness and damping MuJoCo Menagerie gives the Panda's
# shoulder and elbow joints (its joint speed limits are the URDF's, 2.175-2.61 rad/s).
servo: {kp: 4500.0, kv: 450.0}
