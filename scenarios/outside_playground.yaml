# The goal object lies outside the enclosure: the robot cannot get to it.
name: outside_playground
description: The red ball is beyond the playground's wall.
seed: 61
objects:
  - {name: red_ball, type: ball, color: red, place: floor, pose: [2.2, 0.0, 0.0]}
robot:
  pose: [-1.0, -1.0, 0.0]
goal: {type: grasp, object: red_ball}
