# Every drift plant at a typical setting (docs/design.md §9), against the paper's
# hybrid, its rotation-only variant, one NLopt baseline (COBYLA) and the oracle, under
# the honest contract: measured gradients (every probe is a period), 0.25 deg
# polarimeter noise, calibration error as in the reference code. The target is fixed
# ([1, 0, 0]), so every error is the drift's doing. All strategies of a variant see
# the same drift (common random numbers); trial 0 of each is traced for the figures.
experiment: plants
description: every drift plant, hybrid vs rotation-only vs COBYLA vs oracle, fixed target
seed: 20161216
trials: 100
periods: 4000          # 4 ms per trial
period: 1.0e-6         # s
baseline: hybrid
traces: [0]

scenario:
  start_sop: [0, 0, 1]
  drift: {plant: static}
  targets: {plant: fixed, state: [1, 0, 0]}
  device:
    stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}]
  polarimeter: {noise_deg: 0.25}
  calibration: {error_mean: -0.05, error_sd: 0.1}

strategies:
  - {strategy: hybrid}
  - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none}
  - {strategy: nlopt, label: cobyla, algorithm: LN_COBYLA}
  - {strategy: oracle}

variants:
  - name: static
    description: a Haar-random input SOP per trial that never moves (the noise floor)
    scenario: {drift: {plant: static, sop: random}}
  - name: paper_arcs
    description: the reference code's arcs at 6.28 krad/s
    scenario: {drift: {plant: paper_arcs}}
  - name: random_walk
    description: Czegledi et al.'s random walk, linewidth 1 Hz (rms SOP speed 7.1 krad/s)
    scenario: {drift: {plant: random_walk, linewidth: 1}}
  - name: birefringence
    description: OU birefringence rate, rms SOP speed 10 krad/s, tau 1 ms (SUNDIALS CVODE)
    scenario: {drift: {plant: birefringence, rms_speed: 1.0e4, tau: 1.0e-3}}
  - name: waveplates
    description: 100 Brownian waveplates, D = 0.1 rad^2/s (rms SOP speed 10.3 krad/s)
    scenario: {drift: {plant: waveplates, sections: 100, diffusion: 0.1}}
  - name: scrambler
    description: a scrambler ramped from 1 to 200 krad/s over the trial (breakdown speed)
    scenario: {drift: {plant: scrambler, rate: 1000, ramp_to: 2.0e5}}
  - name: lightning
    description: 1 Hz random walk plus 100 krad/s gaussian transients (10 us wide), Poisson, one per 0.5 ms
    scenario: {drift: {plant: lightning, peak: 1.0e5, duration: 1.0e-5, arrivals: poisson, interval: 5.0e-4}}
  - name: replay
    description: a recorded drift (experiments/data/fiber_drift.csv, 1 rad/s) played 10^4 times faster, random start
    scenario: {drift: {plant: replay, file: data/fiber_drift.csv, time_scale: 1.0e4, start: random}}

render:
  sphere: true         # the input (green) and output (red) of each traced trial
  size: 500
  samples: 3
  timeseries: false
  comparison: false    # no sweep axis: the variants are the comparison (summary.csv)
  ecdf: false          # a fixed target: no target changes
