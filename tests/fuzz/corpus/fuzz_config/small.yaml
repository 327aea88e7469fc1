experiment: small
seed: 7
trials: 2
periods: 50
period: 1.0e-6
traces: [0, 1]
scenario:
  start_sop: [0, 0, 1]
  drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}
  targets: {plant: switching, every: 20, order: random}
  device:
    stages:
      - {v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}
    v_limit: 70
  polarimeter: {noise: 0}
  calibration: {error_mean: -0.05, error_sd: 0.1}
strategies:
  - {strategy: hybrid, gradient: oracle, eps: 0.1}
  - {strategy: hybrid, label: hybrid-measured, gradient: measured}
