# Breakdown speed (docs/design.md §9, `scrambler`): every strategy of experiments/
# science.yaml on a scrambler ramped from 1 krad/s, under its honest contract (every
# probe a period, 0.25 deg noise, the reference code's calibration error). A strategy
# breaks down where the moving mean of its time-averaged chord over 100 periods first
# reaches 0.1 after its first lock, placed at that window's middle. The ramps are slow
# (50 and 100 rad/s a period, 5 and 10 krad/s a window) so the figure is the tracker's,
# not the ramp's: the two slopes must agree within their intervals.
experiment: breakdown
description: every strategy's breakdown speed on two slow scrambler ramps, 1 krad/s to 1 and to 2 Mrad/s
seed: 20161219
trials: 100
periods: 20000         # 20 ms per trial
period: 1.0e-6         # s
baseline: hybrid

scenario:
  start_sop: [0, 0, 1]
  drift: {plant: scrambler, rate: 1000, ramp_to: [1.0e6, 2.0e6]}
  targets: {plant: fixed, state: [1, 0, 0]}
  device:
    stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}]
  polarimeter: {noise_deg: 0.25}
  calibration: {error_mean: -0.05, error_sd: 0.1}

strategies:
  - {strategy: zoh}
  - {strategy: oracle}
  - {strategy: oracle, label: oracle-clairvoyant, lookahead: 1}
  - {strategy: hybrid}
  - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none}
  - {strategy: sgd}
  - {strategy: spsa}
  - {strategy: nlopt, label: cobyla, algorithm: LN_COBYLA}
  - {strategy: predictive}
