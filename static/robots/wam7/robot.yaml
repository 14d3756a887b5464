# Barrett WAM 7-DOF with a paddle hand: HERB's left arm in King et al., ICRA 2015.
# Defaults for scenes that name `model: wam7` and leave these out.
name: wam7
description: Barrett WAM, 7 DOF, with a paddle stand-in for the BarrettHand
urdf: wam7.urdf
# The frame held on the push plane: the centre of the hand's paddle.
end_effector: hand
# Mounting plate 0.794 m above the floor: the shoulder centre is 0.40 m above a 0.74 m table
# top, as on HERB; the table then starts 0.2 m in front of the base (see scenes/).
base: [0.0, 0.0, 0.794, 0.0]
# The hand's paddle centre at (0.27, 0.30, 0.82): 8 cm above the table top at its near left
# corner, paddle upright and pointing into the table, elbow out to the left beside the table.
ready: [1.372009, 1.603093, -0.294131, 2.153389, -1.253575, 1.050114, 0.450333]
# Link pairs never checked for self-collision besides adjacent ones. None needed: in 20,000
# uniform random configurations no non-adjacent pair collided in more than 1.2% of them (link3
# and hand, a real fold of the wrist onto the upper arm), so no pair collides by construction.
disable_collisions: []
# Where generated scenes put the table and the goal region (the paper's: rearrange scenes generate).
workspace: {table_position: [0.5, 0.0], table_size: [0.6, 0.8], table_height: 0.74, push_height: 0.08,
            goal: [0.32, -0.22], goal_radius: 0.1}
