# SPDX-License-Identifier: Apache-2.0
# Low obstacles between the courtyard's 0.11 m and 0.20 m boxes: boxes of 0.12, 0.14, 0.16 and 0.18 m
# on asphalt, walked past one at a time at 1 m/s, two straight ahead and two beside the line, for the
# 0.10-0.20 m detection bin (the courtyard alone puts only a few frames into it).
name: low_obstacles
seed: 17
fps: 20
duration_s: 26
ground: {texture: asphalt, albedo: 0.45}
motion: {start: [0, 0], heading_deg: 0, speed_mps: 1.0, path: [[0, 5.2], [0.9, 11], [0.9, 17.2], [0, 23], [0, 30]]}
objects:
  - {kind: box, name: box_012, position: [0.45, 5], size: [0.40, 0.40, 0.12], albedo: 0.60}
  - {kind: box, name: box_014, position: [0.45, 11], size: [0.50, 0.30, 0.14], albedo: 0.30}
  - {kind: box, name: box_016, position: [-0.05, 17], size: [0.40, 0.40, 0.16], albedo: 0.65}
  - {kind: box, name: box_018, position: [-0.45, 23], size: [0.40, 0.40, 0.18], albedo: 0.35}
