#include "framework/config/framework_schemas.hpp"

namespace poltrack {

const Schema<TopOptions>& top_schema() {
  static const Schema<TopOptions> s = [] {
    Schema<TopOptions> s;
    s.text("experiment", &TopOptions::experiment, "name; outputs go to results/<name>/")
        .text("description", &TopOptions::description, "free text, copied to the manifest")
        .integer("seed", &TopOptions::seed, "", "master seed of all random streams", between(0, 9.007199254740991e15))
        .integer("trials", &TopOptions::trials, "count", "Monte Carlo trials per strategy and sweep point",
                 between(1, 1e9))
        .text("baseline", &TopOptions::baseline,
              "label of the strategy paired comparisons refer to (default: the first)")
        .integer("hold_intervals", &TopOptions::hold_intervals, "count",
                 "sub-intervals of each period the continuous-time (time_) metrics integrate over; even, 0 = none",
                 between(0, 64))
        .require("experiment");
    return s;
  }();
  return s;
}

const Schema<ClockOptions>& clock_schema() {
  static const Schema<ClockOptions> s = [] {
    Schema<ClockOptions> s;
    s.integer("periods", &ClockOptions::periods, "periods", "loop periods per trial", between(1, 1e8))
        .number("period", &ClockOptions::period, "s", "loop period T", Range{0.0, 1.0, true, false})
        .plausible("period", 1e-9, 1e-3, "us");
    return s;
  }();
  return s;
}

const Schema<StopRule>& stop_schema() {
  static const Schema<StopRule> s = [] {
    Schema<StopRule> s;
    // The metric's name depends on the experiment's recovery thresholds: checked by the reader.
    s.text("metric", &StopRule::metric, "the metric whose mean must be known well enough (a metric name)")
        .number("half_width", &StopRule::half_width, "metric's unit", "target 95% CI half-width of its mean",
                positive())
        .integer("batch", &StopRule::batch, "count", "trials added per batch", between(1, 1e9))
        .integer("max_trials", &StopRule::max_trials, "count", "cap on trials per strategy and point", between(1, 1e9))
        .require("metric")
        .require("half_width");
    return s;
  }();
  return s;
}

const Schema<RunLimits>& limits_schema() {
  static const Schema<RunLimits> s = [] {
    Schema<RunLimits> s;
    s.number("memory", &RunLimits::memory, "MiB",
             "most memory the run may need by its estimate (0 = half the machine's physical memory)", at_least(0))
        .number("disk", &RunLimits::disk, "MiB",
                "most disk the store and traces may need by the estimate (0 = the file system's free space)",
                at_least(0));
    return s;
  }();
  return s;
}

const Schema<StageParams>& stage_schema() {
  static const Schema<StageParams> s = [] {
    Schema<StageParams> s;
    // Within the drivers' range (v_limit <= 10 kV): no device needs more.
    const Range volts = between(-kMaxVolts, kMaxVolts);
    s.number("v_pi", &StageParams::v_pi, "V", "voltage for a 180 degree TE/TM phase shift (non-zero)", volts)
        .number("v0", &StageParams::v0, "V", "voltage converting all power TE -> TM (non-zero)", volts)
        .number("va_bias", &StageParams::va_bias, "V", "bias of electrode A", volts)
        .number("vc_bias", &StageParams::vc_bias, "V", "bias of electrode C", volts);
    return s;
  }();
  return s;
}

const Schema<PolarimeterOptions>& polarimeter_schema() {
  static const Schema<PolarimeterOptions> s = [] {
    Schema<PolarimeterOptions> s;
    s.number("noise", &PolarimeterOptions::noise, "rad", "angular noise per tangent axis",
             between(0, 3.14159265358979323846))
        .number_alias("noise_deg", &PolarimeterOptions::noise, "deg", 3.14159265358979323846 / 180.0,
                      "the same in degrees", between(0, 180))
        .plausible("noise", 0, 10 * 3.14159265358979323846 / 180.0, "deg")
        .plausible("noise_deg", 0, 10)
        .integer("adc_bits", &PolarimeterOptions::adc_bits, "bits",
                 "ADC resolution of each normalized Stokes component over [-1, 1] (0 = exact)", between(0, 32))
        .number("misalignment", &PolarimeterOptions::misalignment, "rad",
                "fixed rotation between the device's frame and the polarimeter's",
                between(-3.14159265358979323846, 3.14159265358979323846))
        .number_alias("misalignment_deg", &PolarimeterOptions::misalignment, "deg", 3.14159265358979323846 / 180.0,
                      "the same in degrees", between(-180, 180))
        .sop("misalignment_axis", &PolarimeterOptions::misalignment_axis, "unit axis of that rotation [s1, s2, s3]")
        .integer("latency", &PolarimeterOptions::latency, "periods",
                 "the reading of period k describes the output of period k - latency", between(0, kMaxLatency))
        .number("dop", &PolarimeterOptions::dop, "1", "degree of polarization of the light read (|s| of the reading)",
                Range{0.0, 1.0, true, false})
        .number("loss", &PolarimeterOptions::loss, "1", "probability that a reading is lost (loss of light)",
                between(0, 1))
        .integer("loss_start", &PolarimeterOptions::loss_start, "period",
                 "first period of a window of lost readings (0 = no window)", between(0, 1e12))
        .integer("loss_periods", &PolarimeterOptions::loss_periods, "periods", "length of that window",
                 between(0, 1e12))
        .number("window", &PolarimeterOptions::window, "periods",
                "integration time: the reading is the mean Stokes vector over the period's last `window` (0 = "
                "an instantaneous sample; needs hold_intervals > 0)",
                between(0, 1));
    return s;
  }();
  return s;
}

const Schema<CalibrationOptions>& calibration_schema() {
  static const Schema<CalibrationOptions> s = [] {
    Schema<CalibrationOptions> s;
    s.number("error_mean", &CalibrationOptions::error_mean, "V", "mean error of each estimated device parameter",
             between(-kMaxVolts, kMaxVolts))
        .number("error_sd", &CalibrationOptions::error_sd, "V", "standard deviation of that error",
                between(0, kMaxVolts))
        .plausible("error_sd", 0, 5, "mV");
    return s;
  }();
  return s;
}

// Every key the top level of an experiment file may hold.
std::vector<std::string> top_level_keys() {
  std::vector<std::string> k = top_schema().names();
  for (const auto& c : clock_schema().names()) k.push_back(c);
  for (const char* x :
       {"traces", "scenario", "strategies", "variants", "stop", "render", "plugins", "recovery", "limits"})
    k.emplace_back(x);
  return k;
}

// The device section's own scalar key (its lists, stages and initial, are read by hand;
// `model` names the device model, whose parameters are the section's other keys).
const Schema<DeviceOptions>& device_schema() {
  static const Schema<DeviceOptions> s = [] {
    Schema<DeviceOptions> s;
    s.number("v_limit", &DeviceOptions::v_limit, "V", "electrodes saturate at +-v_limit (the driver's range)",
             positive_volts())
        .plausible("v_limit", 1, 200)
        .number("datasheet_sd", &DeviceOptions::datasheet_sd, "V",
                "the data sheet's error: a strategy starts from every configured parameter + datasheet_sd N(0, 1) "
                "per trial (what a fit starts from)",
                between(0, kMaxVolts));
    return s;
  }();
  return s;
}

const Schema<StageSpread>& spread_schema() {
  static const Schema<StageSpread> s = [] {
    Schema<StageSpread> s;
    const char* doc = "half-width of the per-trial uniform draw about the nominal value";
    s.number("v_pi", &StageSpread::v_pi, "V", doc, between(0, kMaxVolts))
        .number("v0", &StageSpread::v0, "V", doc, between(0, kMaxVolts))
        .number("va_bias", &StageSpread::va_bias, "V", doc, between(0, kMaxVolts))
        .number("vc_bias", &StageSpread::vc_bias, "V", doc, between(0, kMaxVolts));
    return s;
  }();
  return s;
}

const Schema<FigureOptions>& figure_schema() {
  static const Schema<FigureOptions> s = [] {
    Schema<FigureOptions> s;
    s.flag("sphere", &FigureOptions::sphere, "one Poincaré-sphere figure per traced trial")
        .flag("timeseries", &FigureOptions::timeseries, "the paper's time-series figure per traced trial")
        .integer("size", &FigureOptions::size, "pixels", "image width and height", between(64, 8192))
        .number("azimuth", &FigureOptions::azimuth, "deg", "view azimuth from +S1 toward +S2", between(-360, 360))
        .number("elevation", &FigureOptions::elevation, "deg", "view elevation above the equator", between(-90, 90))
        .number("point_size", &FigureOptions::point_size, "pixels", "diameter of a plotted SOP", between(0.5, 64))
        .integer("samples", &FigureOptions::samples, "count", "supersampling per axis (1 = none)", between(1, 8))
        .flag("comparison", &FigureOptions::comparison,
              "each metric against each sweep axis, a 95% CI band per strategy")
        .choices("metrics", &FigureOptions::metrics, {}, "metrics of the comparison figures (names as in summary.csv)")
        .flag("ecdf", &FigureOptions::ecdf, "ECDF of periods-to-recover after target changes, per sweep point")
        .flag("speeds", &FigureOptions::speeds,
              "the distribution of the drift's per-period SOP speed over the traced trials, one curve per sweep point")
        .flag("animation", &FigureOptions::animation, "an MP4 of each traced trial on the sphere (ffmpeg)")
        .integer("frames", &FigureOptions::frames, "count", "frames of each animation", between(1, 100000))
        .integer("fps", &FigureOptions::fps, "1/s", "animation frames per second", between(1, 240))
        .integer("trail", &FigureOptions::trail, "periods", "trajectory shown behind the current period (0 = all)",
                 between(0, 1e9))
        .cli_name("metrics", "metric");
    return s;
  }();
  return s;
}

std::vector<OptionSection> framework_sections() {
  std::vector<ParamInfo> top = top_schema().describe();
  for (ParamInfo& p : clock_schema().describe()) top.push_back(std::move(p));
  return {{"", "the experiment", std::move(top)},
          {"scenario.device", "the controller device (its stages below)", device_schema().describe()},
          {"scenario.device.stages[]", "one LiNbO3 stage, in series from the input", stage_schema().describe()},
          {"scenario.device.spread", "per-trial draws of the true stage parameters", spread_schema().describe()},
          {"scenario.polarimeter", "the polarimeter", polarimeter_schema().describe()},
          {"scenario.calibration", "what the strategies' estimated device parameters miss",
           calibration_schema().describe()},
          {"stop", "a stopping rule: trials in batches until a metric's mean is known well enough",
           stop_schema().describe()},
          {"render", "figures drawn at the end of the run", figure_schema().describe()},
          {"limits", "what the run may use, by its estimate", limits_schema().describe()}};
}

std::vector<ParamInfo> override_params() {
  std::vector<ParamInfo> out;
  for (ParamInfo& p : top_schema().describe())
    if (p.name == "trials" || p.name == "seed") out.push_back(std::move(p));
  return out;
}

}  // namespace poltrack
