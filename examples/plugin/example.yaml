# The example plugin (examples/plugin/README.md): its strategy `example_dither` and
# its drift plant `example_precession`, next to the built-in `hold` and `hybrid`.
# Build the plugin first (it lands in build/, next to this file), then
#   poltrack run examples/plugin/example.yaml
experiment: plugin_example
description: example_dither against hold and hybrid, input SOP precessing at 3 krad/s
seed: 7
trials: 20
periods: 2000          # per trial
period: 1.0e-6         # s
plugins: [build/libpoltrack_example.so]   # relative to this file's folder
baseline: hold
traces: [0]

scenario:
  start_sop: [0, 0, 1]
  drift:
    plant: example_precession
    speed: 3000        # rad/s about the axis
    axis: [1, 0, 0]    # Stokes space: a great circle through s3 and s2
  targets:
    plant: switching
    every: 500         # periods
  device:
    stages:
      - {v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}   # V
    v_limit: 70        # V
  polarimeter:
    noise_deg: 0.25

strategies:
  - {strategy: hold}
  - {strategy: example_dither, step: 0.5, eps: 0.05}
  - {strategy: hybrid}
