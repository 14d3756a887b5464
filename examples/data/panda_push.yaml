# The Franka Panda of example-robot-data (pip install example-robot-data), loaded with no edits to its files:
# its package:// meshes are found in the installed package, the fingers are locked, the SRDF gives the collision
# pairs never checked, and the push frame is placed between the fingertips with the tool axis pointing down.
# The start is left out: it is found by inverse kinematics with the hand on the push plane over the table.
format: rearrangement-scene/1
name: panda_push
robot:
  urdf: package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf
  locked_joints: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
  srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
  push_frame: {parent: panda_hand, xyz: [0.0, 0.0, 0.1], up: -z, face: +x}
  base: [0.0, 0.0, 0.74, 0.0]
table:
  position: [0.55, 0.0]
  size: [0.5, 0.7]
  height: 0.74
push_height: 0.1
objects:
- {name: target, shape: box, size: [0.06, 0.06, 0.15], pose: [0.5, -0.1, 0.0], mass: 0.3}
- {name: can, shape: cylinder, size: [0.035, 0.12], pose: [0.62, 0.15, 0.0], mass: 0.4}
goal: {object: target, position: [0.55, 0.15], radius: 0.1}
