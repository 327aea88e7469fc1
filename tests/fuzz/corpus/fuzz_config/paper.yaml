# The paper's reference scenario (docs/design.md §5), from the authors' code:
# one EOSpace-type stage, drift along random arcs at about 6.3 krad/s, a random
# target from four equatorial states every 20 us, 1 us loop.
experiment: paper
description: Garcia & Amaral (arXiv:1603.06751) reference scenario
seed: 20160322
trials: 200
periods: 1000          # per trial
period: 1.0e-6         # s: ADC + polarimeter + DAC loop
traces: [0]            # trial 0 of every strategy gets a per-period trace

scenario:
  start_sop: [0, 0, 1]
  drift:
    plant: paper_arcs
    speed: 6283.185307179586   # rad/s = (2 pi / 200 rad) per 5 periods
    every: 5                   # periods between drift steps
  targets:
    plant: switching
    states: [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    every: 20                  # periods
    order: random
  device:
    stages:
      - {v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}   # V
    v_limit: 70                # V
    initial: [0, 0]            # V (Va, Vc)
  polarimeter:
    noise: 0                   # rad
  calibration:                 # estimated = true + error_mean + error_sd N(0,1), V
    error_mean: -0.05
    error_sd: 0.1

variants:
  - name: reproduction
    description: the reference code - oracle gradient, noise-free polarimeter
    strategies:
      - {strategy: hybrid, gradient: oracle, eps: 0.1, dd: 0.2, m: 1, gain: 10, offset: 0.1}
  - name: honest
    description: measured gradient (every probe is a period), 0.25 deg polarimeter noise
    scenario:
      polarimeter: {noise_deg: 0.25}
    strategies:
      - {strategy: hybrid, gradient: measured, eps: 0.1, dd: 0.2, m: 1, gain: 10, offset: 0.1}

render:                # figures drawn at the end into results/paper/figures/
  sphere: true         # one Poincaré sphere per traced trial
  size: 600            # pixels
  samples: 4           # supersampling per axis
  comparison: false    # the paper's two figures only: no sweep here, and one
  ecdf: false          # strategy per variant
