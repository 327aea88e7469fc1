// Calibration stages a strategy's `calibration:` section picks by `method`
// (framework/loop/calibration.hpp, docs/design.md §10):
//   none   no periods spent: the scenario's stated outcome of an outside calibration,
//          true parameters + error_mean + error_sd N(0, 1) (the reference scenario)
//   fit    K probes, one period each while the input keeps drifting, then the least-
//          squares fit of device_fit.hpp; once, before the strategy's first period
//   refit  the same, and again every `every` periods of the strategy or when its
//          measured chord stays above `above` for `after` periods in a row
// Probe designs: grid — the 2N electrodes on m levels each over +-range, m the
// smallest with m^(2N) >= K, in reflected (Gray) order so successive probes change one
// electrode by one level; random — every electrode uniform in +-range, from the
// trial's probe stream.
#include <array>
#include <cmath>

#include "framework/config/registry.hpp"
#include "strategies/device_fit.hpp"

namespace poltrack {
namespace {

struct NoneOptions {};

class NoneCalibration final : public Calibration {
 public:
  explicit NoneCalibration(std::vector<StageParams> prior) : prior_(std::move(prior)) {}
  bool calibrate(Port&, std::vector<StageParams>& stages) override {
    stages = prior_;
    return true;
  }

 private:
  std::vector<StageParams> prior_;
};

struct FitOptions {
  std::int64_t probes = 64;
  std::string design = "grid";
  double range = 10.0;  // V
  std::int64_t starts = 4;
  std::int64_t every = 0;   // periods; 0 = never
  double above = 0.0;       // measured chord; 0 = off
  std::int64_t after = 50;  // periods
};

class FitCalibration final : public Calibration {
 public:
  FitCalibration(const FitOptions& o, const CalibrationContext& ctx) : opt_(o), ctx_(ctx) {
    probes_.reserve(static_cast<std::size_t>(o.probes));
  }

  bool calibrate(Port& port, std::vector<StageParams>& stages) override {
    probes_.clear();
    const Voltages base = port.initial_voltages();
    Stokes m;
    for (std::int64_t i = 0; i < opt_.probes && !port.done(); ++i) {
      const Reading& r = port.measure(probe(i, base), Phase::calibration);
      if (r.valid && normalize_sop(r.sop, r.target, m)) probes_.push_back({r.applied, m});
    }
    since_ = above_run_ = 0;
    ++fits_;
    const FitResult f = fit_device(probes_, ctx_.nominal, ctx_.v_limit, static_cast<int>(opt_.starts));
    rms_ = f.rms;
    evaluations_ += f.evaluations;
    if (!f.ok) return false;
    stages = f.stages;
    return true;
  }

  bool due(const Reading& r) override {
    ++since_;
    if (opt_.every > 0 && since_ >= opt_.every) return true;
    if (opt_.above <= 0.0) return false;
    Stokes m;
    const bool high = r.valid && normalize_sop(r.sop, r.target, m) && chord_error(m, r.target) > opt_.above;
    above_run_ = high ? above_run_ + 1 : 0;
    return above_run_ >= opt_.after;
  }

  void report(TrialProperties& out) const override {
    out.set("fits", static_cast<double>(fits_));
    out.set("rms_residual", rms_);
    out.set("evaluations", static_cast<double>(evaluations_));
  }

 private:
  Voltages probe(std::int64_t i, const Voltages& base) {
    Voltages v = base;
    const double range = std::min(opt_.range, ctx_.v_limit);
    if (opt_.design == "random") {
      for (int e = 0; e < v.count; ++e) v[e] = range * (2.0 * ctx_.trial.rng.uniform() - 1.0);
      return v;
    }
    const int dims = v.count;
    int m = 1;
    while (std::pow(static_cast<double>(m), dims) < static_cast<double>(opt_.probes)) ++m;
    // Reflected mixed-radix Gray code: digit e counts up or down as the digits above it
    // sum to an even or odd number, so neighbours differ in one electrode by one level.
    std::int64_t rest = i;
    std::array<int, 2 * kMaxStages> digits{};
    for (int e = dims - 1; e >= 0; --e) {
      digits[static_cast<std::size_t>(e)] = static_cast<int>(rest % m);
      rest /= m;
    }
    int parity = 0;
    for (int e = 0; e < dims; ++e) {
      int d = digits[static_cast<std::size_t>(e)];
      if (parity % 2) d = m - 1 - d;
      parity += digits[static_cast<std::size_t>(e)];
      v[e] = m == 1 ? 0.0 : range * (2.0 * d / (m - 1) - 1.0);
    }
    return v;
  }

  FitOptions opt_;
  CalibrationContext ctx_;
  std::vector<Probe> probes_;
  std::int64_t since_ = 0, above_run_ = 0, fits_ = 0, evaluations_ = 0;
  double rms_ = std::nan("");
};

template <class Opt>
void add_fit_fields(Schema<Opt>& s) {
  s.integer("probes", &FitOptions::probes, "periods", "probes K, one period each", between(1, 1e6))
      .choice("design", &FitOptions::design, {"grid", "random"},
              "grid: every electrode on m levels over +-range, Gray order; random: uniform in +-range")
      .number("range", &FitOptions::range, "V", "probe voltages within +-range on every electrode (at most v_limit)",
              positive_volts())
      .integer("starts", &FitOptions::starts, "count", "fits from different starting input SOPs; the best is kept",
               between(1, 100));
}

std::vector<PropertyInfo> fit_properties() {
  return {{"fits", "count", "calibrations run in the trial"},
          {"rms_residual", "1", "rms of |normalized reading - model| over the last fit's probes"},
          {"evaluations", "count", "least-squares cost evaluations over every fit of the trial"}};
}

}  // namespace

void register_calibrations(Registry& r) {
  r.calibrations.add(make_plugin<Calibration>(
      "none", "no periods spent: true parameters + the scenario's calibration error (the reference scenario)",
      Schema<NoneOptions>{},
      [](const NoneOptions&, const CalibrationContext& ctx) { return std::make_unique<NoneCalibration>(ctx.prior); }));

  Schema<FitOptions> fit;
  add_fit_fields(fit);
  Plugin<Calibration> f = make_plugin<Calibration>(
      "fit", "K probe periods, then a least-squares fit of every stage and the input SOP (NLopt BOBYQA)", fit,
      [](const FitOptions& o, const CalibrationContext& ctx) { return std::make_unique<FitCalibration>(o, ctx); });
  f.properties = fit_properties();
  r.calibrations.add(std::move(f));

  Schema<FitOptions> refit;
  add_fit_fields(refit);
  refit
      .integer("every", &FitOptions::every, "periods", "fit again after this many strategy periods (0 = never)",
               between(0, 1e12))
      .number("above", &FitOptions::above, "1", "fit again when the measured chord stays above this (0 = off)",
              between(0, 2))
      .integer("after", &FitOptions::after, "periods", "... for this many periods in a row", between(1, 1e12));
  Plugin<Calibration> rf = make_plugin<Calibration>(
      "refit", "fit, and again on a schedule or when the measured error stays high", refit,
      [](const FitOptions& o, const CalibrationContext& ctx) { return std::make_unique<FitCalibration>(o, ctx); });
  rf.properties = fit_properties();
  r.calibrations.add(std::move(rf));
}

}  // namespace poltrack
