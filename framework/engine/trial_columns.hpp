// The columns of the store's trials table before its two checksums, in order: a
// trial's key, what it was, and its metrics. This one list makes the table's
// definition, the insert, the row a checksum covers and the read (store.cpp), so a
// column is named, typed and placed once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "framework/hardware/device.hpp"
#include "framework/loop/metrics.hpp"

namespace poltrack {

// A field's third argument: a REAL column that may be NULL (an undefined metric).
inline constexpr bool kNullable = true;

// f(name, field, nullable = false) for each column; Trial is a TrialResult or a
// StoredTrial (const or not). `estimated` is stored as JSON text.
template <class Trial, class F>
void visit_trial_columns(Trial& t, const MetricTable& metrics, F&& f) {
  f("point", t.key.point);
  f("strategy", t.key.strategy);
  f("trial", t.key.trial);
  f("oracle_used", t.oracle_used);
  f("seconds", t.seconds);
  f("estimated_json", t.estimated);
  for (std::size_t m = 0; m < kMetricCount; ++m)
    f(metrics[static_cast<Metric>(m)].name, t.metrics.values[m], kNullable);
}

// The column's SQL type, from its field's.
template <class Field>
constexpr const char* sql_type() {
  if constexpr (std::is_same_v<Field, std::vector<StageParams>>)
    return "TEXT";
  else if constexpr (std::is_floating_point_v<Field>)
    return "REAL";
  else
    return "INTEGER";
}

}  // namespace poltrack
