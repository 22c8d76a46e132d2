# The two-stick paradigm: only the short stick is in the hand's reach, only the long stick reaches
# the ball; the short one brings the long one within reach.
name: two_sticks
description: Use the short stick to get the long stick, and the long stick to get the ball.
seed: 21
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: short_stick, type: stick, color: blue, length: 0.30, place: table, pose: [0.0, -0.48, 0.0]}
  - {name: long_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.12, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
