# Response model: Vishay TCND5000 reflective optical sensor (IR emitter 940 nm + PIN
# photodiode, surface mount). Used on the end-effector in experiment 1 (paper section 4.2:
# 18 sensors, "maximum sensed distance of 50 mm").
#
# Signal: the photodiode reverse light current NORMALISED to its maximum (the data sheet's
# "relative" current, 1 = the peak at 6 mm). The paper simulated "voltage output"; for this
# sensor that is a transimpedance front end whose gain the paper does not give, i.e. a fixed
# multiple of this normalised current. Multiply by the front end's V per unit to get volts.
#
# Where the points come from (read this before trusting a digit):
#  - Data sheet facts (text of the data sheet, Rev. 1.2-1.6): peak operating distance 6 mm
#    (distance for maximum CTRrel), operating range within > 20 % relative current 2 mm to
#    25 mm. So relative current = 1.0 at 6 mm and 0.20 at 25 mm: these two points are from the
#    data sheet (the 20 % crossing is read from the stated range, typical unit).
#  - The data sheet figure 'relative reverse light current vs. distance' could not be viewed,
#    so every other point is an ESTIMATE: an inverse-square law from a virtual source behind
#    the sensor face, I/Ipeak = ((6 + a) / (d + a))^2 with d in mm, a = 9.37 mm fitted to pass
#    through the two data sheet points. Between 6 and 25 mm it is an interpolation between
#    data sheet values; 30-50 mm is an extrapolation (the paper's 50 mm maximum is beyond the
#    data sheet's 25 mm). Replace with readings of the figure or a bench calibration when
#    available.
#  - Closer than 6 mm the real current falls again (20 % at 2 mm; ambiguous): the model clamps
#    to the peak (saturation.near: clamp).
#  - Farther than 50 mm / nothing in view: 0 (no reflected light; dark current neglected).
#  - Noise: not from the data sheet; estimated.
sensor: TCND5000
description: >-
  Vishay TCND5000 reflective sensor, photodiode current relative to its peak (6 mm) versus
  distance to a diffuse white target; valid 6-50 mm as in the paper.
signal: {kind: photocurrent, unit: "1"}
source:
  document: >-
    Vishay Semiconductors TCND5000 'Reflective Optical Sensor with PIN Photodiode Output',
    data sheet document number 83795 (Rev. 1.2 04-Sep-06 to Rev. 1.6 12-Jun-14)
  figure: >-
    Features / Product Summary: 'Peak operating distance: 6 mm', 'Operating range within
    > 20 % relative collector current: 2 mm to 25 mm'; the curve between and beyond is
    estimated (see notes)
  conditions: >-
    as the data sheet's basic characteristics (Tamb = 25 degC, reflective test card per the data
    sheet; not restated in the text we found); relative values, independent of emitter current
    in the linear region
  url: "https://dtsheet.com/doc/1623960/tcnd5000-datasheet (data sheet text)"
  notes: >-
    Only the 6 mm (peak, 1.0) and 25 mm (0.20) points come from the data sheet. The others are
    estimated from I/Ipeak = ((6 + a)/(d + a))^2, a = 9.37 mm, fitted through those two points;
    30-50 mm extrapolates beyond the data sheet. Noise estimated.
points:
  # [distance m, relative current 1, origin]
  - [0.006, 1.000, "data sheet: peak operating distance 6 mm (relative current 1)"]
  - [0.010, 0.630, "estimate: inverse-square fit through the data sheet points"]
  - [0.015, 0.398, "estimate: inverse-square fit through the data sheet points"]
  - [0.020, 0.274, "estimate: inverse-square fit through the data sheet points"]
  - [0.025, 0.200, "data sheet: > 20 % operating range ends at 25 mm"]
  - [0.030, 0.152, "estimate: extrapolated inverse-square fit"]
  - [0.040, 0.097, "estimate: extrapolated inverse-square fit"]
  - [0.050, 0.067, "estimate: extrapolated inverse-square fit (paper: maximum 50 mm)"]
valid_range: [0.006, 0.050]
saturation:
  near: clamp  # < 6 mm: the peak value (real current falls again towards contact)
  far: 0.0     # > 50 mm or no object: no reflected light
noise:
  sd: 0.005       # [1], estimate
  relative: 0.02  # [1], estimate
# materials: per-material multipliers (black, transparent, shiny) are added in a later step.
units: {distance: m, signal: "1"}
produced_by: "skinaid skin/response issue: hand-written from the sources cited above"
date: 2026-12-14
