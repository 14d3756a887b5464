# Twelve movable objects, more than the paper's scenes have: `rearrange scenes generate --count 3
# --objects 12 --seed 2026`, the second scene (its numbers rounded to 4 decimals): footprints cover 16% of the table.
format: rearrangement-scene/1
name: twelve_objects
robot: {model: wam7}
table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}
push_height: 0.08
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.5831, 0.1455, -1.3601], mass: 0.3, color: '#2ca02c'}
  - {name: can1, shape: cylinder, size: [0.035, 0.1161], pose: [0.6986, 0.0945, 0.6614], mass: 0.6699, color: '#1f77b4'}
  - {name: box2, shape: box, size: [0.101, 0.0569, 0.1412], pose: [0.3308, -0.1968, -0.6574], mass: 0.2144, color: '#d62728'}
  - {name: can3, shape: cylinder, size: [0.0373, 0.1468], pose: [0.3899, 0.1762, -2.6714], mass: 0.3719, color: '#7f7f7f'}
  - {name: can4, shape: cylinder, size: [0.0464, 0.1167], pose: [0.6441, -0.2287, 2.322], mass: 0.6662, color: '#ff7f0e'}
  - {name: can5, shape: cylinder, size: [0.0536, 0.1381], pose: [0.4708, 0.0906, 1.9017], mass: 0.7239, color: '#9467bd'}
  - {name: box6, shape: box, size: [0.1196, 0.0691, 0.1374], pose: [0.5103, -0.2153, -2.3024], mass: 0.2561, color: '#8c564b'}
  - {name: can7, shape: cylinder, size: [0.0421, 0.1962], pose: [0.4372, -0.0769, 1.0745], mass: 0.2868, color: '#e377c2'}
  - {name: can8, shape: cylinder, size: [0.039, 0.1236], pose: [0.6961, 0.2621, 2.4183], mass: 0.5943, color: '#bcbd22'}
  - {name: box9, shape: box, size: [0.0868, 0.0926, 0.1049], pose: [0.498, 0.2705, -2.309], mass: 0.4605, color: '#17becf'}
  - {name: box10, shape: box, size: [0.0674, 0.1337, 0.1598], pose: [0.552, -0.118, 1.1028], mass: 0.2925, color: '#2ca02c'}
  - {name: can11, shape: cylinder, size: [0.0392, 0.1599], pose: [0.2999, 0.0321, -2.4408], mass: 0.428, color: '#1f77b4'}
goal: {object: target, position: [0.32, -0.22], radius: 0.1}
