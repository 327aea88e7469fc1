#include "framework/config/framework_schemas.hpp"

namespace poltrack {

const Schema<TopOptions>& top_schema() { return schema_of<TopOptions>(); }

const Schema<ClockOptions>& clock_schema() { return schema_of<ClockOptions>(); }

const Schema<StopRule>& stop_schema() { return schema_of<StopRule>(); }

const Schema<RunLimits>& limits_schema() { return schema_of<RunLimits>(); }

const Schema<StageParams>& stage_schema() { return schema_of<StageParams>(); }

const Schema<PolarimeterOptions>& polarimeter_schema() { return schema_of<PolarimeterOptions>(); }

const Schema<CalibrationOptions>& calibration_schema() { return schema_of<CalibrationOptions>(); }

// Every key the top level of an experiment file may hold.
std::vector<std::string> top_level_keys() {
  std::vector<std::string> k = top_schema().names();
  for (const auto& c : clock_schema().names()) k.push_back(c);
  for (const char* x :
       {"traces", "scenario", "strategies", "variants", "stop", "render", "plugins", "recovery", "limits"})
    k.emplace_back(x);
  return k;
}

const Schema<DeviceOptions>& device_schema() { return schema_of<DeviceOptions>(); }

const Schema<StageSpread>& spread_schema() { return schema_of<StageSpread>(); }

const Schema<FigureOptions>& figure_schema() { return schema_of<FigureOptions>(); }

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
