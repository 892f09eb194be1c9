# Short test scenario (tests and CI): the default outer tunnel with UWB, ~25 s, 3 s standing still at the start.
name: test_short
description: 25 s in the structured outer tunnel near the UWB anchors (tests, CI)
seed: 7
motion:
  still_start: 3.0
  still_end: 1.0
  travel: 6.0
