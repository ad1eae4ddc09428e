# SPDX-License-Identifier: Apache-2.0
# /etc/glasses/glasses.yaml: the configuration of the glasses service (docs/run.md, "Configuration
# file" lists every key; a key left out keeps its default). Checked at every start: a bad key or
# value stops the service with one line in the journal and exit status 78, which systemd does not
# restart (RestartPreventExitStatus=78); fix the file and `systemctl restart glasses`.
run:
  self_test: true       # the motors left, centre, right in turn at the start
  ready_phrase: Ready   # spoken once the aid runs, before "Waiting for camera"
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
