# The tracking-science suite (docs/design.md §10, "The predictive tracker"): every kind
# of strategy — the zero-order-hold bound, both oracles, the paper's hybrid with its measured gradient and
# without its stabilizer, SGD, SPSA, COBYLA (the best NLopt tracker of experiments/
# compare.yaml) and the predictive tracker — on every kind of drift, under the honest
# contract: every probe is a period, 0.25 deg polarimeter noise, and the reference
# code's calibration error (each parameter off by N(-0.05, 0.1) V per trial). The
# target is fixed ([1, 0, 0]) for (a)-(d), so every error is the drift's
# doing; (e) is the reference scenario with its switching targets; `fit` replaces the
# error model by each strategy's own calibration fit; (f)-(j) put the loop's flaws on the
# scrambler at 100 krad/s: polarimeter latency, the device's lag, both, an integrating
# polarimeter and 1 deg noise. All strategies see
# the same drift at a point (common random numbers); trial 0 is traced. Breakdown
# speeds need longer, slower ramps: experiments/breakdown.yaml.
experiment: science
description: the zoh bound, both oracles, hybrid, rotation-only, sgd, spsa, cobyla and predictive on every drift, fixed target
seed: 20161218
trials: 200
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
  - {strategy: zoh}                                          # the bound: per hold the setting of least time-averaged chord
  - {strategy: oracle}                                       # latency-limited: acts on the last reading's truth
  - {strategy: oracle, label: oracle-clairvoyant, lookahead: 1}  # the truth at the end of the hold it acts in
  - {strategy: hybrid}
  - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none}
  - {strategy: sgd}
  - {strategy: spsa}
  - {strategy: nlopt, label: cobyla, algorithm: LN_COBYLA}
  - {strategy: predictive}

variants:
  - name: scrambler
    description: (a) a scrambler at a constant rate, 6 krad/s to 1 Mrad/s
    scenario: {drift: {plant: scrambler, rate: [6000, 30000, 60000, 100000, 200000, 500000, 1000000]}}
  - name: random_walk
    description: (b) Czegledi et al.'s random walk, linewidths for rms SOP speeds of about 6, 30, 60, 100 and 200 krad/s
    scenario: {drift: {plant: random_walk, linewidth: [0.716, 17.9, 71.6, 199, 796]}}
  - name: birefringence
    description: (c) OU birefringence rate, rms SOP speed 10 krad/s, tau 1 ms (SUNDIALS CVODE)
    scenario: {drift: {plant: birefringence, rms_speed: 1.0e4, tau: 1.0e-3}}
  - name: lightning
    description: (d) 1 Hz random walk plus 100 krad/s gaussian transients (10 us wide), Poisson, one per 0.5 ms
    scenario: {drift: {plant: lightning, peak: 1.0e5, duration: 1.0e-5, arrivals: poisson, interval: 5.0e-4}}
  - name: reference
    description: (e) the reference scenario - paper_arcs at 6.28 krad/s, a target from four every 20 periods
    scenario:
      drift: {plant: paper_arcs}
      targets: {plant: switching, every: 20, order: random}
  - name: fit
    description: the scrambler at 6 and 100 krad/s, every strategy calibrated by its own fit (K = 8 probes while the input moves)
    scenario: {drift: {plant: scrambler, rate: [6000, 100000]}}
    strategies:
      - {strategy: zoh}
      - {strategy: oracle}
      - {strategy: oracle, label: oracle-clairvoyant, lookahead: 1}
      - {strategy: hybrid, calibration: {method: fit, probes: 8}}
      - {strategy: hybrid, label: hybrid-rotation-only, stabilizer: none, calibration: {method: fit, probes: 8}}
      - {strategy: sgd, calibration: {method: fit, probes: 8}}
      - {strategy: spsa, calibration: {method: fit, probes: 8}}
      - {strategy: nlopt, label: cobyla, algorithm: LN_COBYLA, calibration: {method: fit, probes: 8}}
      - {strategy: predictive, calibration: {method: fit, probes: 8}}

  - name: latency1
    description: (f) the scrambler at 100 krad/s read 1 period late; predictive identifies the latency, predictive-told is told it
    scenario: {drift: {plant: scrambler, rate: 100000}, polarimeter: {latency: 1}}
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
      - {strategy: predictive, label: predictive-told, latency: 1, tau: 0}
  - name: latency3
    description: (f) the same read 3 periods late
    scenario: {drift: {plant: scrambler, rate: 100000}, polarimeter: {latency: 3}}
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
      - {strategy: predictive, label: predictive-told, latency: 3, tau: 0}
  - name: tau0p3
    description: (g) the scrambler at 100 krad/s with a device response of 0.3 us (linbo3 lag); predictive identifies it
    scenario: {drift: {plant: scrambler, rate: 100000}, device: {tau: 0.3e-6}}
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
      - {strategy: predictive, label: predictive-told, latency: 0, tau: 0.3e-6}
  - name: tau1
    description: (g) the same with a device response of 1 us
    scenario: {drift: {plant: scrambler, rate: 100000}, device: {tau: 1.0e-6}}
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
      - {strategy: predictive, label: predictive-told, latency: 0, tau: 1.0e-6}
  - name: latency3_tau1
    description: (h) latency 3 periods and a 1 us device response together
    scenario: {drift: {plant: scrambler, rate: 100000}, polarimeter: {latency: 3}, device: {tau: 1.0e-6}}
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
      - {strategy: predictive, label: predictive-told, latency: 3, tau: 1.0e-6}
  - name: window
    description: (i) the scrambler at 100 krad/s read by a polarimeter integrating over the whole period
    scenario: {drift: {plant: scrambler, rate: 100000}, polarimeter: {window: 1}}
  - name: noise1
    description: (j) the scrambler at 100 krad/s with 1 deg polarimeter noise
    scenario: {drift: {plant: scrambler, rate: 100000}, polarimeter: {noise_deg: 1}}

render:
  sphere: false
  timeseries: false
  comparison: true
  metrics: [time_chord_mean, time_frac_chord_gt_0p1]
  ecdf: true
  speeds: true
