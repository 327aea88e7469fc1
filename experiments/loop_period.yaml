# The loop period a drift needs (docs/design.md §4): the zero-order-hold bound, the
# latency-limited oracle, the paper's hybrid and its rotation-only variant, and the
# predictive tracker on a scrambler at 100 krad/s and 1 Mrad/s, with the loop period T
# swept from 0.1 to 2 us at a fixed 4000 periods a trial, under the honest contract (every
# probe a period, 0.25 deg noise, the reference code's calibration error). A held setting's
# time-averaged chord is about rT/4 at best, so the question an FPGA design asks — which T
# keeps the error a receiver sees below a given chord at a given drift speed — is read off
# these curves.
experiment: loop_period
description: time-averaged chord against the loop period T = 0.1 .. 2 us at 100 krad/s and 1 Mrad/s
seed: 20161220
trials: 100
periods: 4000
period: [1.0e-7, 2.0e-7, 5.0e-7, 1.0e-6, 2.0e-6]   # s
baseline: hybrid

scenario:
  start_sop: [0, 0, 1]
  drift: {plant: scrambler, rate: [100000, 1000000]}
  targets: {plant: fixed, state: [1, 0, 0]}
  device:
    stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}]
  polarimeter: {noise_deg: 0.25}
  calibration: {error_mean: -0.05, error_sd: 0.1}

strategies:
  - {strategy: zoh}
  - {strategy: oracle}
  - {strategy: hybrid}
  - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none}
  - {strategy: predictive}

render:
  sphere: false
  timeseries: false
  comparison: true
  metrics: [time_chord_mean, time_frac_chord_gt_0p1]
  ecdf: false
  speeds: false
