# SPDX-License-Identifier: Apache-2.0
# The obstacle-free base walk of the evaluation sweep (glasses sim evaluate --sweep, docs/simulator.md
# "Sweep"): 20 s with two turns and the head motion of free_walk_tiles.yaml. The sweep replaces the
# ground texture, contrast and albedo, the noise, the right camera's gain/offset, the blur and the
# seed; every alarm is a false alarm.
name: sweep_free
seed: 31
fps: 20
duration_s: 20
ground: {texture: tiles, tile_size_m: 0.40, grout_m: 0.012, albedo: 0.55}
motion:
  start: [0, 0]
  path: [[0, 7], [-2, 13], [-2, 30]]
  speed_mps: 1.0
  roll_amplitude_deg: 4
  pitch_amplitude_deg: 3
  yaw_amplitude_deg: 5
