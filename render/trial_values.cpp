#include "render/trial_values.hpp"

#include <fmt/format.h>

#include <cmath>

#include "framework/core/fnv1a.hpp"
#include "framework/format/columns.hpp"
#include "framework/format/results_layout.hpp"
#include "render/csv_table.hpp"

namespace poltrack::render {

TrialValues TrialValues::read(const std::filesystem::path& trials_csv, const std::vector<std::string>& metrics) {
  CsvReader r(trials_csv, "trials table");
  const std::size_t c_point = r.column(columns::point), c_label = r.column(columns::strategy);
  std::vector<std::size_t> cols;
  for (const std::string& m : metrics) cols.push_back(r.column(m));
  TrialValues out;
  while (r.next()) {
    const std::int64_t point = r.integer(c_point);
    if (point < 0) r.fail(fmt::format("column '{}': {} is negative", columns::point, point));
    const std::string& label = r.cell(c_label);
    if (label.empty()) r.fail("empty strategy label");
    ++out.trials_[{point, label}];
    for (std::size_t k = 0; k < cols.size(); ++k) {
      auto& list = out.values_[{point, label, metrics[k]}];
      if (r.cell(cols[k]).empty()) continue;  // a property the strategy does not declare
      const double v = r.number(cols[k]);
      if (std::isfinite(v)) list.push_back(v);
    }
  }
  return out;
}

const std::vector<double>& TrialValues::of(std::int64_t point, const std::string& label,
                                           const std::string& metric) const {
  static const std::vector<double> none;
  const auto it = values_.find({point, label, metric});
  return it == values_.end() ? none : it->second;
}

std::size_t TrialValues::trials(std::int64_t point, const std::string& label) const {
  const auto it = trials_.find({point, label});
  return it == trials_.end() ? 0 : it->second;
}

std::optional<TrialValues> read_listed_trial_values(const std::filesystem::path& dir, const Manifest& manifest,
                                                    const std::vector<std::string>& metrics, std::vector<bool>& found) {
  const std::string_view file = layout::file_of(layout::Export::trials);
  found.assign(metrics.size(), false);
  if (!manifest.lists(file)) return std::nullopt;
  CsvReader header(dir / file, "trials table");
  std::vector<std::string> names;
  for (std::size_t k = 0; k < metrics.size(); ++k)
    if ((found[k] = header.find(metrics[k]).has_value())) names.push_back(metrics[k]);
  if (names.empty()) return std::nullopt;
  return TrialValues::read(dir / file, names);
}

MeanInterval mean_interval_of(const TrialValues& values, std::int64_t point, const std::string& label,
                              const std::string& metric) {
  return bootstrap_mean_interval(values.of(point, label, metric),
                                 fnv1a(label + "\x1f" + metric) + static_cast<std::uint64_t>(point));
}

}  // namespace poltrack::render
