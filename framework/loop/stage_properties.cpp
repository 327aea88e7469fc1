#include "framework/loop/stage_properties.hpp"

#include <fmt/format.h>

#include <cmath>

#include "framework/format/names.hpp"

namespace poltrack {
namespace {

constexpr const char* kErrorRms = "error_rms";

std::string error_name(std::string_view field, std::size_t stage) {
  return stage_name(std::string(field) + "_err", stage);
}

}  // namespace

std::vector<PropertyInfo> drawn_stage_properties(const DeviceOptions& d) {
  std::vector<PropertyInfo> out;
  if (!d.spread.any()) return out;
  for (std::size_t k = 1; k <= d.stages.size(); ++k)
    for (const auto& f : StageParams::fields())
      out.push_back({stage_name(f.name, k), std::string(f.unit),
                     fmt::format("true {} {} of stage {}, as drawn for the trial", f.meaning, f.name, k)});
  return out;
}

void report_drawn_stages(const std::vector<StageParams>& drawn, TrialProperties& out) {
  for (std::size_t k = 0; k < drawn.size(); ++k)
    visit_fields(drawn[k], [&](const auto& f, double v) { out.set(stage_name(f.name, k + 1), v); });
}

std::vector<PropertyInfo> calibration_error_properties(std::size_t stages) {
  std::vector<PropertyInfo> out{
      {kErrorRms, "V",
       "rms over every stage's four parameters of estimated minus true, the truth taken when the last "
       "fit ended"}};
  for (std::size_t k = 1; k <= stages; ++k)
    for (const auto& f : StageParams::fields())
      out.push_back(
          {error_name(f.name, k), std::string(f.unit),
           fmt::format("estimated minus true {} of stage {}, the truth taken when the last fit ended", f.name, k)});
  return out;
}

void report_calibration_errors(const std::vector<StageParams>& estimated, const std::vector<StageParams>& truth,
                               TrialProperties& out) {
  if (truth.empty()) return;
  double sum = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k)
    for (const auto& f : StageParams::fields()) {
      const double d = estimated[k].*f.member - truth[k].*f.member;
      out.set(error_name(f.name, k + 1), d);
      sum += d * d;
    }
  out.set(kErrorRms, std::sqrt(sum / static_cast<double>(StageParams::fields().size() * truth.size())));
}

}  // namespace poltrack
