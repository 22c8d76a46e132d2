# Fig. 17.4a: stack one cylinder on another.
name: stacking
description: Put the yellow cylinder on the purple one.
seed: 71
objects:
  - {name: yellow_cylinder, type: cylinder, color: yellow, radius: 0.03, height: 0.08, place: floor, pose: [-1.25, 0.45, 0.0]}
  - {name: purple_cylinder, type: cylinder, color: purple, radius: 0.035, height: 0.10, place: floor, pose: [-1.05, 0.50, 0.0]}
robot:
  pose: [-1.15, 0.0, 1.5707963]
goal: {type: stack, object: yellow_cylinder, target: purple_cylinder}
