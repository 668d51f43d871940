<?xml version="1.0"?>
<!--
  Grey/colour camera models for the vision stack (issue 7), in ViSP's vpXmlParserCamera format.
  hand_rgb: a 640x480 camera on the end effector (the paper's "camera on the end effector", 4.3.2);
  static_rgb: the same sensor behind the user. Pinhole without distortion (the simulated images
  are rendered without lens distortion); px = py = 600 px gives a 56 x 44 degree field of view,
  typical of webcam-class modules. Values chosen by hand (not a calibration), 2026-12-14.
  Units: pixels. Read with skinaid::vision::load_visp_camera(path, name, 640, 480).
-->
<root>
  <camera>
    <name>hand_rgb</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600</px>
      <py>600</py>
      <u0>319.5</u0>
      <v0>239.5</v0>
    </model>
  </camera>
  <camera>
    <name>static_rgb</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600</px>
      <py>600</py>
      <u0>319.5</u0>
      <v0>239.5</v0>
    </model>
  </camera>
</root>
