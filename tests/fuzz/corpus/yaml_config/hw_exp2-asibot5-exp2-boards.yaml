# Hardware skin of the experiment-2 arm (asibot5, skin calib/skins/asibot5-exp2.yaml, Si1143
# proximity sensors): which link board and sensor id feeds each signal of the aid, and the fault
# gate's limits (include/skinaid/hw/hardware_skin.hpp; README "Hardware skin and faults").
#
# channels: auto  -> board id = layout link index (0 = first link of the layout), each board
#                    numbers its Si1143 sensors first (0, 1, ...) and then its taxels, in layout
#                    order. The firmware (tools/firmware/link_board) reports sensor ids this way.
# taxel_scale     -> taxel force per ADC count [N/count]: ASSUMED 10-bit ADC over a 0-10 N
#                    force-sensing resistor range; replace with a bench calibration per taxel
#                    (list the channels explicitly with their own scale and offset).
# Proximity signals stay in Si1143 ADC counts (scale 1): the aid maps counts through
# calib/sensors/si1143.yaml.
hardware_skin:
  stale_after: 0.05       # [s]: 2.5 ticks of the 50 Hz aid; boards stream at 500 Hz
  recovery_samples: 5     # [1]: good samples per channel after reinitialisation
  stuck_samples: 50       # [1]: identical consecutive Si1143 counts (0.1 s at 500 Hz); noise is
                          #      10 counts RMS, so an unchanged reading means a stuck sensor
  taxel_scale: 0.01       # [N/count], assumed (see above)
  channels: auto
produced_by: "hand-written (issue 8, hardware skin)"
date: 2026-12-17
