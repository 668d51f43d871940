	# Depth camera model: a PMD CamBoard nano-like time-of-flight camera (pmdtechnologies, PhotonICs
# 19k-S3 sensor, 850 nm modulated illumination): 160 x 120 pixels, about 90 x 68 deg field of
# view, short range, up to 90 frames per second. A candidate hand-mounted camera (issue 6: low
# resolution, wide field of view, short range, its own noise).
#
# Frames and units: optical frame x right, y down, z forward; intrinsics in pixels (pixel centres
# at integer coordinates, u = column, v = row), lengths in metres, rate in hertz. Depth is z in the
# camera frame (the driver's Cartesian z, not the radial distance). The pose comes from the scene
# (`cameras`) or a robot link (perception::CameraMount). File format: see kinect-v1.yaml.
#
# Where the numbers come from (read this before trusting a digit):
#  - 160 x 120 px, 90 x 68 deg, up to 90 fps: the CamBoard nano product brief as commonly quoted.
#    fx = 80 px and fy = 88.95 px are DERIVED from it (fx = 80 / tan(45 deg),
#    fy = 60 / tan(34 deg), pixel edge to pixel edge), no lens calibration; cx, cy the centre.
#  - range 0.05-1.0 m: the short-range (gesture / near-field) use the board was sold for; beyond
#    about 1 m the low illumination power gives too little signal. ESTIMATE.
#  - quantisation 0.5 mm: ESTIMATE (the driver delivers floating-point distances; the step
#    stands for the phase resolution).
#  - noise sd(z) = a + b z^2 with a = 2 mm, b = 0.008 /m (1 cm at 1 m, about 1 % of the
#    distance): ESTIMATES in the order of magnitude of published ToF evaluations; ToF noise
#    really depends on the returned amplitude (reflectance, integration time), which the model
#    folds into the quadratic term. Replace with a bench calibration.
#  - invalid pixels per material: ESTIMATES. Black surfaces return too little amplitude, shiny
#    ones saturate or cause multipath, transparent ones pass or mix returns (flying pixels).
camera: pmd-nano
description: >-
  PMD CamBoard nano-like ToF: 160x120 @ 90 Hz, ~90x68 deg field of view, 0.05-1.0 m,
  sd = 0.002 + 0.008 z^2 m, holes on black / shiny / transparent surfaces (estimated)
intrinsics: {width: 160, height: 120, fx: 80.0, fy: 88.95, cx: 79.5, cy: 59.5}
range: {min: 0.05, max: 1.0}  # [m], on depth z
quantisation: 0.0005          # [m]
noise: {model: "a + b z^2", a: 0.002, b: 0.008}  # a [m], b [1/m]
rate: 90                      # [Hz]
invalid: {matte: 0.0, black: 0.20, shiny: 0.30, transparent: 0.70}  # probability [1]
source:
  document: >-
    pmdtechnologies CamBoard nano product brief (resolution 160 x 120, field of view 90 x 68 deg,
    up to 90 fps); noise, range and invalid-pixel values estimated, see the header comment
  notes: "focal lengths derived from the field of view; no calibration of a real unit"
units: {intrinsics: px, range: m, quantisation: m, noise_a: m, noise_b: 1/m, rate: Hz, invalid: "1"}
produced_by: "skinaid perception issue 6: hand-written from the sources cited above"
date: 2026-12-15
