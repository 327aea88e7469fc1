# How fast a drift does the paper's hybrid survive? The reference scenario
# (docs/design.md §5) with the drift speed swept log-spaced from 1 to 100 krad/s;
# the hybrid with the honest measured gradient against the reference code's
# oracle gradient, on the same trials at each speed (paired comparison).
experiment: drift_sweep
description: hybrid, measured vs oracle gradient, drift speed 1-100 krad/s
seed: 20160322
trials: 100
periods: 1000
period: 1.0e-6          # s
baseline: hybrid-measured

scenario:
  start_sop: [0, 0, 1]
  drift:
    plant: paper_arcs
    speed: {from: 1000, to: 100000, steps: 5, scale: log}   # rad/s
    every: 5
  targets: {plant: switching, every: 20, order: random}
  device:
    stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}]
  polarimeter: {noise_deg: 0.25}
  calibration: {error_mean: -0.05, error_sd: 0.1}

strategies:
  - {strategy: hybrid, label: hybrid-measured, gradient: measured}
  - {strategy: hybrid, label: hybrid-oracle, gradient: oracle}

render:                # figures drawn at the end into results/drift_sweep/figures/
  sphere: false        # no traces in this sweep
  timeseries: false
  comparison: true     # each metric against drift speed, 95% CI band per strategy
  metrics: [chord_mean, track_chord_p99, recover_0p1_mean]
  ecdf: true           # periods-to-recover after target changes, one figure per speed
