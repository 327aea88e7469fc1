experiment: small
seed: 7
trials: 2
periods: 50
recovery: [0.2, 0.05]
scenario:
  drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}
  targets: {plant: switching, every: 20, order: random}
  device:
    stages:
      - {v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}
      - {v_pi: -10.5, v0: 9.5}
    initial: [0, 0, 1, 1]
strategies:
  - {strategy: hybrid, gradient: oracle, eps: 0.1}
variants:
  - name: base
  - name: still
    scenario:
      drift: {plant: static}
      targets: {plant: fixed, state: [0, 1, 0]}
  - name: other
    strategies:
      - {strategy: spsa, gains: decaying, a: 0.5}
      - {strategy: sgd, label: sgd-momentum, momentum: 0.5, start: random}
      - {strategy: nlopt, algorithm: [LN_COBYLA, LN_BOBYQA], budget: 40, box: principal}
      - {strategy: oracle}
      - {strategy: hold}
render: {sphere: false, timeseries: true, size: 400, metrics: [chord_mean], ecdf: false}
plugins: [lib/example.so]
