# SPDX-License-Identifier: Apache-2.0
# An obstacle-free walk of 65 s (1300 frames at 20 fps) over asphalt with
# gentle turns and normal head motion: every alarm is a false alarm.
name: free_walk
seed: 7
fps: 20
duration_s: 65
ground: {texture: asphalt, albedo: 0.45, contrast: 1.0}
motion:
  start: [0, 0]
  path: [[0, 15], [5, 28], [5, 40], [-3, 55], [-3, 70]]
  speed_mps: 1.0
  roll_amplitude_deg: 2
  pitch_amplitude_deg: 2
  yaw_amplitude_deg: 5
