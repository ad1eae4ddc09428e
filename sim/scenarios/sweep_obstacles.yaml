# SPDX-License-Identifier: Apache-2.0
# The base walk with obstacles of the evaluation sweep (docs/simulator.md "Sweep"): 20 s straight
# on at 1 m/s past boxes of 0.30, 0.15 and 0.20 m and thin poles (5 cm and 10 cm across, 2.5 m
# high) beside the walking line. The first box is 2.6 m ahead at the start, so that a few seconds
# of the walk (the `make test` subset) already see it come into range and pass.
name: sweep_obstacles
seed: 41
fps: 20
duration_s: 20
ground: {texture: tiles, tile_size_m: 0.40, grout_m: 0.012, albedo: 0.55}
motion: {start: [0, 0], heading_deg: 0, speed_mps: 1.0}
objects:
  - {kind: box, name: box_030, position: [0.0, 2.8], size: [0.40, 0.40, 0.30], albedo: 0.45}
  - {kind: pole, name: pole_010, position: [0.35, 5.8], radius_m: 0.05, height_m: 2.5, albedo: 0.35}
  - {kind: box, name: box_015, position: [-0.40, 8.8], size: [0.40, 0.40, 0.15], albedo: 0.60}
  - {kind: pole, name: pole_005, position: [-0.30, 11.8], radius_m: 0.025, height_m: 2.5,
     albedo: 0.30}
  - {kind: box, name: box_020, position: [0.45, 14.8], size: [0.40, 0.40, 0.20], albedo: 0.40}
  - {kind: pole, name: pole_010b, position: [-0.35, 17.8], radius_m: 0.05, height_m: 2.5,
     albedo: 0.65}
