experiment: mc
seed: 11
trials: 12
periods: 300
scenario:
  drift: {plant: paper_arcs, speed: [3000, 30000]}
  targets: {plant: switching}
  polarimeter: {noise_deg: 0.25}
strategies:
  - {strategy: hybrid, gradient: oracle}
  - {strategy: hybrid, label: h, gradient: measured, eps: {from: 0.05, to: 0.2, steps: 2}}
stop: {metric: chord_mean, half_width: 0.004, batch: 8, max_trials: 60}
