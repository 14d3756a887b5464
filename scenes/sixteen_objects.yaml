# Sixteen movable objects: `rearrange scenes generate --count 3 --objects 16 --seed 2026`, the third
# scene (its numbers rounded to 4 decimals): footprints cover 22% of the table.
format: rearrangement-scene/1
name: sixteen_objects
robot: {model: wam7}
table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}
push_height: 0.08
objects:
  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.2937, 0.1411, -3.0258], mass: 0.3, color: '#2ca02c'}
  - {name: box1, shape: box, size: [0.0987, 0.0683, 0.1753], pose: [0.3793, 0.1991, -1.1754], mass: 0.7836, color: '#1f77b4'}
  - {name: can2, shape: cylinder, size: [0.0319, 0.1253], pose: [0.5352, 0.2193, -1.9386], mass: 0.2711, color: '#d62728'}
  - {name: can3, shape: cylinder, size: [0.0363, 0.1303], pose: [0.4179, -0.1176, 1.086], mass: 0.2172, color: '#7f7f7f'}
  - {name: can4, shape: cylinder, size: [0.0472, 0.156], pose: [0.5223, 0.0036, 1.1676], mass: 0.2641, color: '#ff7f0e'}
  - {name: can5, shape: cylinder, size: [0.0532, 0.1905], pose: [0.7092, 0.1254, 1.7721], mass: 0.7804, color: '#9467bd'}
  - {name: can6, shape: cylinder, size: [0.0477, 0.1176], pose: [0.4408, -0.2588, -2.2122], mass: 0.7989, color: '#8c564b'}
  - {name: box7, shape: box, size: [0.0769, 0.1346, 0.1994], pose: [0.6664, 0.0056, -2.453], mass: 0.386, color: '#e377c2'}
  - {name: can8, shape: cylinder, size: [0.0341, 0.1235], pose: [0.5433, -0.3038, -0.8029], mass: 0.2368, color: '#bcbd22'}
  - {name: can9, shape: cylinder, size: [0.0318, 0.1554], pose: [0.3449, 0.0588, 1.0888], mass: 0.4629, color: '#17becf'}
  - {name: box10, shape: box, size: [0.101, 0.1076, 0.1355], pose: [0.6998, 0.2485, -0.2443], mass: 0.3281, color: '#2ca02c'}
  - {name: can11, shape: cylinder, size: [0.0462, 0.1982], pose: [0.3272, -0.1469, 0.063], mass: 0.3163, color: '#1f77b4'}
  - {name: can12, shape: cylinder, size: [0.0537, 0.1918], pose: [0.6499, -0.167, -0.3482], mass: 0.4541, color: '#d62728'}
  - {name: can13, shape: cylinder, size: [0.0421, 0.182], pose: [0.3417, -0.2813, -1.3541], mass: 0.3582, color: '#7f7f7f'}
  - {name: can14, shape: cylinder, size: [0.034, 0.1293], pose: [0.5361, 0.1065, 2.718], mass: 0.4562, color: '#ff7f0e'}
  - {name: box15, shape: box, size: [0.0693, 0.1144, 0.1712], pose: [0.5451, -0.108, -1.2626], mass: 0.7019, color: '#9467bd'}
goal: {object: target, position: [0.32, -0.22], radius: 0.1}
