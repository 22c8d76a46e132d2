# The GNOSYS playground of Fig. 17.1: a 3 x 3 m enclosure, a table with a groove along x and a
# trap in it, balls, cylinders, a long blue stick and two short red magnetic sticks.
name: playground
description: The playground of Fig. 17.1 with the robot beside the table.
seed: 1
traps:
  - {at: 0.72}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.4}
  - {name: red_ball, type: ball, color: red, place: floor, pose: [1.0, 1.0, 0.0]}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [-0.1, -0.45, 0.0]}
  - {name: red_stick_a, type: stick, color: red, length: 0.35, magnetic: true, place: table, pose: [0.45, 0.40, 0.0]}
  - {name: red_stick_b, type: stick, color: red, length: 0.35, magnetic: true, place: table, pose: [-0.45, 0.40, 0.0]}
  - {name: yellow_cylinder, type: cylinder, color: yellow, radius: 0.03, height: 0.08, place: floor, pose: [-1.1, 0.9, 0.0]}
  - {name: purple_cylinder, type: cylinder, color: purple, radius: 0.035, height: 0.10, place: floor, pose: [1.1, -1.0, 0.0]}
robot:
  pose: [-0.2, -0.93, 1.5707963]
goal: {type: reach, object: red_ball}
