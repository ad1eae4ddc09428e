# SPDX-License-Identifier: Apache-2.0
# People crossing the path: one from the left 2 m ahead, one from the right about 1.2 m ahead, and
# one walking towards the wearer 0.6 m beside the walking line. Pedestrians: 0.5 x 0.3 x 1.75 m.
name: crossing
seed: 3
fps: 20
duration_s: 16
ground: {texture: asphalt, albedo: 0.45}
motion: {start: [0, 0], speed_mps: 1.0}
objects:
  - {kind: pedestrian, name: from_left, position: [-3, 5], velocity: [1.0, 0]}
  - {kind: pedestrian, name: from_right, position: [13, 12], velocity: [-1.2, 0], albedo: 0.35}
  - {kind: pedestrian, name: oncoming, position: [0.6, 25], velocity: [0, -0.8], yaw_deg: 90,
     albedo: 0.6}
