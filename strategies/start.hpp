// Where a search-type strategy starts: the port's initial voltages, or a point
// drawn uniformly in +-start_range V on every driven electrode from the strategy's stream.
#pragma once

#include <algorithm>
#include <string>

#include "framework/config/schema.hpp"
#include "framework/core/random.hpp"
#include "framework/loop/port.hpp"

namespace poltrack {

struct StartOptions {
  std::string start = "initial";  // initial | random
  double start_range = 10.0;      // V
};

inline Voltages start_voltages(const StartOptions& o, Port& port, RandomStream& rng) {
  Voltages v = port.initial_voltages();
  if (o.start != "random") return v;
  const double lim = std::min(o.start_range, port.calibrated_device().v_limit());
  for (int i = 0; i < 2 * port.driven_stages(); ++i) v[i] = lim * (2.0 * rng.uniform() - 1.0);
  return v;
}

template <class Opt>
void add_start_fields(Schema<Opt>& s) {
  s.choice("start", static_cast<std::string Opt::*>(&StartOptions::start), {"initial", "random"},
           "initial: the scenario's initial voltages; random: uniform in +-start_range on every electrode")
      .number("start_range", static_cast<double Opt::*>(&StartOptions::start_range), "V",
              "half-width of the random start", positive_volts());
}

}  // namespace poltrack
