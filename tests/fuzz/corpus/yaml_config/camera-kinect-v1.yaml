	# Depth camera model: Microsoft Kinect for Xbox 360 (Kinect v1, PrimeSense PS1080 structured
# light), depth stream 640 x 480 at 30 Hz, as delivered by libfreenect / OpenNI in millimetres
# (registered to nothing: the depth camera's own optical frame).
#
# Frames and units: optical frame x right, y down, z forward; intrinsics in pixels (pixel centres
# at integer coordinates, u = column, v = row), lengths in metres, rate in hertz. Depth is z in the
# camera frame (not the ray length). The pose of a camera is not here: it comes from the scene's
# `cameras` map (a fixed camera, e.g. scenes/fridge `behind_user`) or from a robot link
# (perception::CameraMount, hand-mounted).
#
# File format (perception::load_camera_model; unknown keys are errors):
#   camera, description, intrinsics {width, height, fx, fy, cx, cy}, range {min, max},
#   quantisation, noise {model: "a + b z^2", a, b}, rate, invalid {matte, black, shiny,
#   transparent}, and the self-description keys source, units, produced_by, date.
#
# Where the numbers come from (read this before trusting a digit):
#  - fx = fy = 580 px: the value commonly cited for the Kinect v1 depth (IR) camera; published
#    calibrations range 575-595 px (ROS openni_camera default 575.8; N. Burrus' calibration
#    fx 594.2, fy 591.0). cx, cy: the image centre (319.5, 239.5). Field of view from these:
#    57.8 x 44.9 deg, matching the official 57 x 43 deg. Calibrate a real unit before use.
#  - range 0.5-4.0 m: the official "default" range of the sensor (0.8-4.0 m) widened at the near
#    end to the ~0.5 m below which the device reports no depth.
#  - quantisation 1 mm: the OpenNI / libfreenect millimetre depth output. (The device's real
#    step comes from 1/8-pixel disparity and grows with z^2, about 2 mm at 1 m and 3-4 cm at 4 m;
#    modelled here by the noise, not the step: a simplification.)
#  - noise sd(z) = a + b z^2: random error grows with the square of depth (Khoshelham and Oude
#    Elberink 2012: from a few mm at close range to about 4 cm at 5 m; Nguyen, Izadi and Lovell
#    2012 fit axial sd = 0.0012 + 0.0019 (z - 0.4)^2 m). a = 0.0012 m from Nguyen et al.;
#    b = 0.0028 /m, the upper end of the published fits (1.2 cm at 2 m, 4.6 cm at 4 m): a
#    conservative choice, an ESTIMATE.
#  - invalid pixels per material: ESTIMATES (no measured fractions found). Structured light
#    needs a diffuse return of the projected speckle: black IR-absorbing paint returns little,
#    shiny metal reflects the pattern away (holes except near the specular spot), glass and
#    clear plastic let it through or refract it. Replace with measurements of the real surfaces.
camera: kinect-v1
description: >-
  Kinect v1 depth stream 640x480 @ 30 Hz, pinhole fx = fy = 580 px, 0.5-4.0 m, 1 mm steps,
  sd = 0.0012 + 0.0028 z^2 m, holes on black / shiny / transparent surfaces (estimated)
intrinsics: {width: 640, height: 480, fx: 580.0, fy: 580.0, cx: 319.5, cy: 239.5}
range: {min: 0.5, max: 4.0}   # [m], on depth z
quantisation: 0.001           # [m]
noise: {model: "a + b z^2", a: 0.0012, b: 0.0028}  # a [m], b [1/m]
rate: 30                      # [Hz]
invalid: {matte: 0.0, black: 0.30, shiny: 0.40, transparent: 0.85}  # probability [1]
source:
  document: >-
    K. Khoshelham, S. Oude Elberink, 'Accuracy and Resolution of Kinect Depth Data for Indoor
    Mapping Applications', Sensors 12(2):1437-1454, 2012; C. V. Nguyen, S. Izadi, D. Lovell,
    'Modeling Kinect Sensor Noise for Improved 3D Reconstruction and Tracking', 3DIMPVT 2012;
    Microsoft Kinect for Windows sensor specifications (field of view 57 x 43 deg, 30 fps)
  url: "https://www.mdpi.com/1424-8220/12/2/1437"
  notes: >-
    focal length: commonly cited value (published calibrations 575-595 px); noise b and all
    invalid-pixel probabilities are estimates, see the header comment
units: {intrinsics: px, range: m, quantisation: m, noise_a: m, noise_b: 1/m, rate: Hz, invalid: "1"}
produced_by: "skinaid perception issue 6: hand-written from the sources cited above"
date: 2026-12-15
