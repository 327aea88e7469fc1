#include "framework/engine/trial_factory.hpp"

namespace poltrack {

RandomStream trial_stream(const ExperimentConfig& cfg, const TrialKey& key, Purpose purpose) {
  return RandomStream(
      StreamKey{cfg.seed, static_cast<std::uint32_t>(key.point), static_cast<std::uint32_t>(key.trial), purpose});
}

std::vector<StageParams> true_stages(const ExperimentConfig& cfg, const TrialKey& key) {
  RandomStream rng = trial_stream(cfg, key, Purpose::device);
  return draw_stages(cfg.point(key.point).scenario.device, rng);
}

std::vector<StageParams> calibrated_stages(const ExperimentConfig& cfg, const TrialKey& key) {
  const ScenarioSpec& sc = cfg.point(key.point).scenario;
  RandomStream rng = trial_stream(cfg, key, Purpose::calibration);
  const double mean = sc.calibration.error_mean, sd = sc.calibration.error_sd;
  std::vector<StageParams> est = true_stages(cfg, key);
  for (StageParams& p : est) visit_fields(p, [&](const auto&, double& x) { x += mean + sd * rng.normal(); });
  return est;
}

PreparedTrial make_trial(const ExperimentConfig& cfg, const TrialKey& key, const TrialOptions& opt) {
  const SweepPoint& point = cfg.point(key.point);
  const ScenarioSpec& sc = point.scenario;
  const StrategySpec& spec = point.strategy(key.strategy);

  TrialContext ctx;
  ctx.stages = static_cast<int>(sc.device.stages.size());
  ctx.clock = point.clock;
  if (opt.periods) ctx.clock.periods = *opt.periods;
  ctx.start_sop = sc.start_sop;
  ctx.hold_intervals = cfg.hold_intervals;
  auto with_stream = [&](Purpose p) {
    TrialContext c = ctx;
    c.rng = trial_stream(cfg, key, p);
    return c;
  };

  PreparedTrial t;
  EnvironmentSetup setup;
  setup.clock = ctx.clock;
  // Before its calibration a strategy knows the data sheet, drawn away from the truth.
  RandomStream datasheet_rng = trial_stream(cfg, key, Purpose::datasheet);
  const std::vector<StageParams> datasheet = datasheet_stages(sc.device, datasheet_rng);
  setup.calibrated_device = Device(datasheet, sc.device.v_limit);
  CalibrationContext cal;
  cal.trial = with_stream(Purpose::probes);
  cal.nominal = datasheet;
  cal.v_limit = sc.device.v_limit;
  cal.prior = calibrated_stages(cfg, key);
  setup.calibration = spec.calibration.make(cal);
  setup.polarimeter = Polarimeter(sc.polarimeter);
  setup.s_in0 = sc.start_sop;
  setup.initial_voltages = Voltages::zeros(ctx.stages);
  setup.driven_stages = spec.driven_stages > 0 ? spec.driven_stages : ctx.stages;
  for (std::size_t i = 0; i < sc.device.initial.size(); ++i)
    setup.initial_voltages[static_cast<int>(i)] = sc.device.initial[i];
  DeviceModelContext dev;
  dev.rng = trial_stream(cfg, key, Purpose::device);
  dev.stages = draw_stages(sc.device, dev.rng);  // the model's own draws continue the stream
  dev.v_limit = sc.device.v_limit;
  dev.initial = setup.initial_voltages;
  dev.period_s = ctx.clock.period_s;
  setup.device = sc.device_model.make(dev);
  setup.drift = sc.drift.make(with_stream(Purpose::drift));
  setup.targets = sc.targets.make(with_stream(Purpose::targets));
  setup.polarimeter_rng = trial_stream(cfg, key, Purpose::polarimeter);
  setup.trace = opt.trace;
  setup.recovery = cfg.recovery;
  setup.hold_intervals = cfg.hold_intervals;
  t.environment = std::make_unique<SimEnvironment>(std::move(setup));  // runs the calibration
  const Device& est = t.environment->calibrated_device();
  for (int k = 0; k < est.stages(); ++k) t.estimated.push_back(est.stage(k));
  // A strategy knows its readings, not the truth: only an oracle is told the start SOP.
  TrialContext strategy_ctx = with_stream(Purpose::strategy);
  if (!spec.built.oracle) strategy_ctx.start_sop = unknown_sop();
  t.strategy = spec.built.make(strategy_ctx);
  return t;
}

}  // namespace poltrack
