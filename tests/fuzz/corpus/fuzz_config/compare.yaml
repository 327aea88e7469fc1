# Every strategy on the reference scenario (docs/design.md §5) under the honest
# contract: measured gradients (every probe is a period and its error counts),
# 0.25 deg polarimeter noise, calibration error as in the reference code — at drift
# speeds of 1, 6, 30 and 100 krad/s. All strategies at a speed see the same trials,
# so the comparison table is paired; the oracle is the lower bound, hold the
# uncontrolled reference.
experiment: compare
description: all strategies, measured gradients, 0.25 deg noise, drift 1-100 krad/s
seed: 20160322
trials: 100
periods: 1000
period: 1.0e-6          # s
baseline: hybrid

scenario:
  start_sop: [0, 0, 1]
  drift:
    plant: paper_arcs
    speed: [1000, 6283.185307179586, 30000, 100000]   # rad/s
    every: 5
  targets: {plant: switching, every: 20, order: random}
  device:
    stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}]
  polarimeter: {noise_deg: 0.25}
  calibration: {error_mean: -0.05, error_sd: 0.1}

strategies:
  - {strategy: hybrid}                                   # the paper's, honest
  - {strategy: hybrid, label: hybrid-spsa, stabilizer: spsa}
  - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none}
  - {strategy: sgd}
  - {strategy: sgd, label: sgd-momentum, momentum: 0.5}
  - {strategy: spsa}
  - {strategy: nlopt, label: cobyla, algorithm: LN_COBYLA}
  - {strategy: nlopt, label: bobyqa, algorithm: LN_BOBYQA}
  - {strategy: nlopt, label: neldermead, algorithm: LN_NELDERMEAD}
  - {strategy: nlopt, label: sbplx, algorithm: LN_SBPLX}
  - {strategy: nlopt, label: praxis, algorithm: LN_PRAXIS}
  - {strategy: oracle}
  - {strategy: hold}

render:                # figures drawn at the end into results/compare/figures/
  sphere: false        # no traces in this comparison
  timeseries: false
  comparison: true     # each metric against drift speed, 95% CI band per strategy
  metrics: [chord_mean, track_chord_p99]
  ecdf: true           # periods-to-recover per speed, the oracle as reference
