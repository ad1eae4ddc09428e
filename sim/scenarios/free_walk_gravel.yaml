# SPDX-License-Identifier: Apache-2.0
# The obstacle-free walk of free_walk.yaml on a gravel path: 65 s, every alarm is a false alarm.
name: free_walk_gravel
seed: 13
fps: 20
duration_s: 65
ground: {texture: gravel, albedo: 0.5}
motion:
  start: [0, 0]
  path: [[0, 20], [3, 35], [3, 50], [0, 70]]
  speed_mps: 1.0
  roll_amplitude_deg: 2
  pitch_amplitude_deg: 2
  yaw_amplitude_deg: 5
