# SPDX-License-Identifier: Apache-2.0
# The aid's configuration, read by `glasses run` at every start (the service's too). Every key and
# its range: /usr/share/doc/glasses/ (docs/run.md in the source). A bad key or value stops the
# service with one line in the journal (journalctl -u glasses) and exit status 78, and systemd
# does not restart it until the file is fixed (then: sudo systemctl restart glasses).
# Keys left out keep their defaults. This file is a conffile: upgrades keep your changes.
run:
  fps: 20              # the glasses' sensor rate, frames per second
  queue_frames: 4      # frames between the link and processing (the newest is taken)
  self_test: true      # the motors' test pattern (left, centre, right) at every start
  ready_phrase: "ready"  # spoken once the aid runs (the camera may still be missing)
stereo:
  disparities: 64      # search range D: 32, 64 or 128
  census: 9x7          # census window: 5x5, 7x7 or 9x7
  uniqueness: 0        # percent; 0 disables the test
  lr_tolerance: 3      # left-right check in pixels; -1 disables it
  median: true         # 3x3 median on the disparity
# The sensor's native size, 752x480 (README "The sensor's native size"; the binned 320x240 is the
# recommended mode: like for like, with the native pixels' twice the noise, it sees noisy floors the
# native size cannot match). For the native size start with its calibration (glasses run --calib
# /usr/share/glasses/calib/glasses-752x480.yaml, or a native calibration in the glasses' flash) and
# uncomment the block below: the 5 % alarm share of the binned 640-column view over the native 752
# columns (0.05 x 640 / 752: the same solid angle), so objects are signalled earlier (measured on
# the ten standard walks: >= 0.20 m at 1-3 m 65 -> 71 %, 0.10-0.20 m 51 -> 58 %, hanging 85 -> 88 %,
# no false turn-on). Keep the other defaults at the native size: speckle_radius_px 3 and the size
# filter only lost hanging objects and the kerb there, and the confidence needs no scaling.
# feedback:
#   alarm_fraction: 0.0426
