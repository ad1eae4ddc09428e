# SPDX-License-Identifier: Apache-2.0
# Strong head motion: roll +-12 deg, pitch +-8 deg and yaw +-10 deg while walking past three boxes;
# tests roll compensation and the ground line under pitch.
name: head_motion
seed: 6
fps: 20
duration_s: 30
ground: {texture: tiles, tile_size_m: 0.35}
motion:
  start: [0, 0]
  speed_mps: 1.0
  sway_m: 0.04
  bob_m: 0.025
  roll_amplitude_deg: 12
  roll_hz: 0.5
  pitch_amplitude_deg: 8
  pitch_hz: 0.4
  yaw_amplitude_deg: 10
  yaw_hz: 0.25
objects:
  - {kind: box, name: box_a, position: [0.3, 6], size: [0.4, 0.4, 0.4]}
  - {kind: box, name: box_b, position: [-0.4, 14], size: [0.5, 0.5, 0.3], albedo: 0.6}
  - {kind: box, name: box_c, position: [0.2, 22], size: [0.4, 0.4, 0.5], albedo: 0.4}
