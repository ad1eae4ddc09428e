# SPDX-License-Identifier: Apache-2.0
# A 2.5 m wide corridor with a nearly texture-less floor: walls 1.25 m to both sides (in the side
# regions, within the alarm range), one low box in the middle and an end wall the wearer stops
# 1.5 m before.
name: corridor
seed: 4
fps: 20
duration_s: 22
ground: {texture: plain, albedo: 0.6}
motion: {start: [0, 0], path: [[0, 18.5]], speed_mps: 1.0}
objects:
  - {kind: wall, name: wall_left, from: [-1.25, -2], to: [-1.25, 20.1], height_m: 2.5, thickness_m: 0.1}
  - {kind: wall, name: wall_right, from: [1.25, -2], to: [1.25, 20.1], height_m: 2.5, thickness_m: 0.1,
     albedo: 0.55}
  - {kind: wall, name: end_wall, from: [-1.3, 20.05], to: [1.3, 20.05], height_m: 2.5, albedo: 0.45}
  - {kind: box, name: box_mid, position: [0.2, 10], size: [0.5, 0.4, 0.3], albedo: 0.4}
