# A fresh run for the independent check of the exports (tests/check_outputs.py):
# enough trials for the Wilcoxon test's normal approximation (beyond 50 pairs), with
# target changes for the recovery and ERT tables, small enough to run in a second.
experiment: independent_check
seed: 35
trials: 80
periods: 400
period: 1.0e-6
scenario:
  start_sop: [0, 0, 1]
  drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}
  targets: {plant: switching, every: 20, order: random}
  polarimeter: {noise_deg: 0.25}
strategies:
  - {strategy: hybrid}
  - {strategy: sgd}
  - {strategy: hybrid, label: hybrid-spsa, stabilizer: spsa}
  - {strategy: hold}
