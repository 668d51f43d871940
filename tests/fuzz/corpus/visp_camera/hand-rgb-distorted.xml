<?xml version="1.0"?>
<!--
  A hand camera with lens distortion (issue 7), in ViSP's vpXmlParserCamera format: the
  640x480 sensor of hand-rgb.xml (px = py = 600 px, principal point at the image centre) behind a
  lens with barrel distortion, ViSP's perspectiveProjWithDistortion model (u = u0 + px x (1 + kud
  r^2), r^2 = x^2 + y^2 of the undistorted normalised coordinates). kud = -0.12 moves the image
  corners 25.6 px towards the centre, typical of webcam-class modules. kdu = 0.1343 is the
  least-squares fit over the image of ViSP's pixel-to-metre approximation to the exact inverse of
  kud (off by up to 1.8 px at the corners; skinaid inverts kud exactly, vision/lens.hpp). The
  pinhole model is the same px, py, u0, v0 without the distortion term. Values chosen by hand (the
  ground truth of the simulated distorted captures, not a calibration), 2026-12-17.
  Units: pixels, kud and kdu dimensionless. Read with skinaid::vision::load_visp_camera(path,
  "hand_rgb_distorted", 640, 480, vpCameraParameters::perspectiveProjWithDistortion).
-->
<root>
  <camera>
    <name>hand_rgb_distorted</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600</px>
      <py>600</py>
      <u0>319.5</u0>
      <v0>239.5</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>600</px>
      <py>600</py>
      <u0>319.5</u0>
      <v0>239.5</v0>
      <kud>-0.12</kud>
      <kdu>0.1343</kdu>
    </model>
  </camera>
</root>
