# Response model: Silicon Labs Si1143 digital proximity / ambient light sensor on I2C
# (active reflectance, external IR LED pulsed 25.6 us, 16-bit PS measurement). Used for all
# proximity sensors in experiment 2 (paper section 5.2) and on the AMOR hardware (section 6:
# "work from approx. 5 cm to 40 cm", noisy on black, transparent or shiny surfaces).
#
# Signal: the PS1 measurement in ADC counts (PS1_DATA, 16 bit, 0..65535), ambient-subtracted
# by the device, including an ADC offset of about 256 counts (reported for the sibling Si1145;
# assumed here), so a reading with nothing in view sits near 256, not 0.
#
# Where the points come from (read this before trusting a digit):
#  - NO counts-versus-distance curve could be found for this part (the Si114x data sheet and
#    AN498 "Si114x Designer's Guide" section 4 'Proximity Measurements' describe the method,
#    not a calibration table we could read). EVERY POINT BELOW IS AN ESTIMATE.
#  - Shape: counts = 256 + K / d^2 (d in m), the irradiance fall-off for a target that fills
#    the field of view (the data sheet notes the fall-off reaches the 4th power of distance for
#    small objects; a robot link mostly sees large surfaces: shelves, walls, the user).
#  - Scale: K = 100 counts m^2, chosen (not measured) so that 5 cm stays below the 16-bit full
#    scale (40256 counts) and 40 cm is ~60 noise sd above the background (625 counts), matching
#    the paper's 5-40 cm working range. Assumed conditions: one LED at a high drive setting
#    (e.g. PS_LED1 = 180 mA), PS_ADC_GAIN = 0, normal signal range, a large diffuse light
#    target, ambient < 1 klx. Counts scale about linearly with LED current and reflectance.
#    Replace with a bench calibration of the AMOR sensors when available.
#  - Closer than 5 cm: clamp to the 5 cm value (a real device may saturate or overflow the
#    ADC there, and optical crosstalk adds a constant).
#  - Farther than 40 cm / nothing in view: 256 counts, the ADC offset (background).
#  - Noise: 10 counts RMS from the sibling Si1145/46/47-M01 data sheet Table 2 ('Large
#    infrared photodiode noise, all gain settings: 10 ADC counts RMS'), plus an estimated 5 %.
#    Black / transparent / shiny surfaces need per-material terms (a later step).
sensor: Si1143
description: >-
  Silicon Labs Si1143 PS1 reading (ADC counts incl. ~256 offset) versus distance to a large
  diffuse target; ESTIMATED inverse-square shape and scale, valid 5-40 cm as in the paper.
signal: {kind: counts, unit: counts}
source:
  document: >-
    Silicon Labs Si1141/42/43 data sheet 'Proximity/Ambient Light Sensor IC with I2C
    Interface' (Rev. 1.1-1.44); AN498 'Si114x Designer's Guide' (Rev. 0.7); Si1145/46/47-M01
    data sheet (noise figure only)
  figure: >-
    no curve used: data sheet section 2.2 'Proximity Sensing' (range up to 50 cm with a single
    pulse below 3 klx; reflectance drop up to the 4th power of distance for small objects) and
    Table 2 'Performance Characteristics' (LED drive currents 5.6-359 mA) and the register map
    (16-bit PS1 data and PS1_TH threshold words)
  conditions: >-
    assumed: one external 850 nm LED at about 180 mA, 25.6 us pulse, PS_ADC_GAIN = 0, normal
    signal range, large diffuse light target filling the field of view, ambient < 1 klx
  url: "https://www.silabs.com/documents/public/data-sheets/Si114x.pdf"
  notes: >-
    All points are estimates from counts = 256 + 100 / d^2 (d in m); the 256-count background is
    the device's intentional ADC offset (users of the sibling Si1145 report dark readings of
    254-260, Adafruit forum 'SI1145 Strange readings'). Noise sd 10 counts from the
    Si1145/46/47-M01 data sheet, relative 5 % estimated.
points:
  # [distance m, PS1 counts, origin]
  - [0.050, 40256, "estimate: 256 + 100/d^2"]
  - [0.075, 18034, "estimate: 256 + 100/d^2"]
  - [0.100, 10256, "estimate: 256 + 100/d^2"]
  - [0.150, 4700, "estimate: 256 + 100/d^2"]
  - [0.200, 2756, "estimate: 256 + 100/d^2"]
  - [0.250, 1856, "estimate: 256 + 100/d^2"]
  - [0.300, 1367, "estimate: 256 + 100/d^2"]
  - [0.350, 1072, "estimate: 256 + 100/d^2"]
  - [0.400, 881, "estimate: 256 + 100/d^2 (paper: works to about 40 cm)"]
valid_range: [0.05, 0.40]
saturation:
  near: clamp  # < 5 cm: the 5 cm value
  far: 256     # > 40 cm or no object: ADC offset / background [counts]
noise:
  sd: 10          # [counts], Si1145-M01 data sheet (sibling part)
  relative: 0.05  # [1], estimate
# materials: per-material multipliers (black, transparent, shiny) are added in a later step.
units: {distance: m, signal: counts}
produced_by: "skinaid skin/response issue: hand-written from the sources cited above"
date: 2026-12-14
