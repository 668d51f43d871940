# Response model: Sharp GP2D120 analog infrared distance sensor (triangulation, PSD).
# Used on the arm in experiment 1 (paper section 4.2: 50 of the 68 IR sensors, "maximum sensed
# distance of 400 mm", signal = output voltage from the data sheet calibration curve).
#
# Where the points come from (read this before trusting a digit):
#  - 0.04 m and 0.30 m are the data sheet's typical values (Electro-optical Characteristics
#    table): Vo(L = 30 cm) = 0.40 V typ (0.25 min, 0.55 max); output change from 30 cm to
#    4 cm dVo = 2.25 V typ (1.95 min, 2.55 max), hence Vo(4 cm) = 0.40 + 2.25 = 2.65 V.
#  - The points in between follow the data sheet figure "Analog Output Voltage vs. Distance
#    to Reflective Object". We could not view the figure itself; the values are third-party
#    readings of that curve, which agree with each other to 0.1 V:
#      (a) jssdn/RRCon-Robotlib, src/gp2x.h: 1 cm steps from 0 to 40 cm in 0.1 V units,
#          "based on the specifications provided from the manufacturer";
#      (b) INEX / mikroElektronika "Robotics experiment with PIC microcontroller", user manual
#          p. 66, Table 5-1 "The relation of GP2D120 output voltage ... and measured
#          distance" (0.1 V steps, whole centimetres).
#    So each of those voltages is read off a plotted curve with 0.1 V resolution: treat them
#    as +-0.05 V (a few per cent of the distance) and as typical, not guaranteed, values.
#  - 30-40 cm: outside the data sheet's specified measuring range (4-30 cm). The paper treats
#    the sensor as sensing up to 400 mm, so the valid range here extends to 0.40 m, with the
#    curve's tail from source (a) only (0.3 V at 38-40 cm). The slope there is about 1 V/m, so
#    0.02 V of noise is ~2 cm of distance: distances inverted from that segment are coarse.
#  - Closer than 4 cm the real output peaks (~3 cm) and then falls again (ambiguous);
#    this model clamps to the 4 cm value instead (saturation.near: clamp).
#  - Farther than 40 cm / nothing in view: the output settles near its floor; the model
#    returns 0.30 V (= the 40 cm value; data sheet Vo min at 30 cm is 0.25 V).
#  - Noise: not in the text of the data sheet we found; estimated (0.02 V plus 2 %).
sensor: GP2D120
description: >-
  Sharp GP2D120 analog IR distance sensor (4-30 cm specified, used to 40 cm), output voltage
  versus distance to a 90 % reflectance white target, typical unit at 25 degC, Vcc = 5 V.
signal: {kind: analog_voltage, unit: V}
source:
  document: "Sharp GP2D120 data sheet (GP2D120XJ00F), Optoelectronic Device, Sharp Microelectronics"
  figure: >-
    Electro-optical Characteristics table (Vo at L = 30 cm, dVo for L = 30 cm -> 4 cm) and the
    figure 'Analog Output Voltage vs. Distance to Reflective Object' (as transcribed by the two
    third-party tables named in the notes)
  conditions: >-
    Kodak R-27 gray card, white side (90 % reflectivity); Ta = 25 degC; Vcc = 5 V DC; typical
    values; L = distance from the sensor to the reflective object
  url: "https://pdf.elecfans.com/SHARP/GP2D120XJ00F.html (data sheet text)"
  notes: >-
    Curve voltages between 4 and 30 cm: readings of the data sheet figure from
    jssdn/RRCon-Robotlib src/gp2x.h (gp2d120_lut, 0.1 V steps) cross-checked with the INEX /
    mikroElektronika PIC robotics manual Table 5-1; 40 cm from RRCon-Robotlib only. Noise
    estimated.
points:
  # [distance m, output V, origin]
  - [0.04, 2.65, "data sheet table: 0.40 V typ at 30 cm + 2.25 V typ change 30->4 cm"]
  - [0.05, 2.30, "curve reading (RRCon 2.3 V; INEX 2.2-2.5 V -> 5 cm)"]
  - [0.06, 2.00, "curve reading (RRCon 2.0 V; INEX 1.9-2.1 V -> 6 cm)"]
  - [0.07, 1.80, "curve reading (RRCon 1.8 V; INEX 1.7-1.8 V -> 7 cm)"]
  - [0.08, 1.60, "curve reading (RRCon 1.6 V; INEX 1.5-1.6 V -> 8 cm)"]
  - [0.10, 1.30, "curve reading (RRCon 1.3 V; INEX 1.3 V -> 10 cm)"]
  - [0.12, 1.10, "curve reading (RRCon 1.1 V; INEX 1.1 V -> 12 cm)"]
  - [0.14, 0.90, "curve reading (RRCon 0.9 V; INEX 0.9 V -> 14 cm)"]
  - [0.16, 0.80, "curve reading (RRCon 0.8 V at 15-17 cm; INEX 0.8 V -> 16 cm)"]
  - [0.19, 0.70, "curve reading (RRCon 0.7 V at 18-20 cm; INEX 0.7 V -> 19 cm)"]
  - [0.22, 0.60, "curve reading (RRCon 0.6 V at 21-24 cm; INEX 0.6 V -> 22 cm)"]
  - [0.26, 0.50, "curve reading (RRCon 0.5 V at 25-29 cm; INEX 0.5 V -> 26 cm)"]
  - [0.30, 0.40, "data sheet table: Vo typ at L = 30 cm (min 0.25, max 0.55)"]
  - [0.40, 0.30, "beyond the specified range: curve tail reading (RRCon 0.3 V at 38-40 cm)"]
valid_range: [0.04, 0.40]
saturation:
  near: clamp   # < 4 cm: the 4 cm value (real output folds back below ~3 cm; not modelled)
  far: 0.30     # > 40 cm or no object: output floor [V]
noise:
  sd: 0.02        # [V], estimate
  relative: 0.02  # [1], estimate
# materials: per-material multipliers (black, transparent, shiny) are added in a later step.
units: {distance: m, signal: V}
produced_by: "skinaid skin/response issue: hand-written from the sources cited above"
date: 2026-12-14
