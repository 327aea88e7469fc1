// Units where users write them: an option whose schema gives it a unit takes its
// plain number in that unit (the SI number the schema documents) or a number with
// any unit of the same dimension — `period: 1 us`, `noise: 0.25 deg`,
// `speed: 100 krad/s`, `linewidth: 71.6 Hz`, `dd: 10 mV`. One table per dimension
// (units.cpp) says which units each is and their factors; a unit outside it is an
// error naming the accepted ones.
//
// And values that are allowed but unlikely: an option may carry a plausible range
// with the likely mistake behind a value outside it ("did you mean 1 deg?"). Such a
// value is a warning, collected while an experiment is read (ConfigWarnings) and
// shown on the console and in the manifest; `poltrack run --strict` makes it an error.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace poltrack {

struct UnitFactor {
  std::string_view name;
  double factor;  // a value in this unit times factor is the value in the option's unit
};

// The units a value of an option in `unit` may be written in, `unit` itself first;
// just `unit` when its dimension has no table (and nothing for "" or "1").
std::vector<UnitFactor> units_for(std::string_view unit);
// The factor that takes a value written in `written` to `unit` (one of units_for(unit)),
// or nullopt when `written` is none of them.
std::optional<double> factor_to(std::string_view unit, std::string_view written);

// "1 us", "1us", "0.25 deg", "-3 dB": the number and the unit's text (trimmed), or
// nullopt when the text does not start with a finite number followed by a unit.
struct WrittenQuantity {
  double number = 0.0;
  std::string unit;
};
std::optional<WrittenQuantity> split_quantity(std::string_view text);

// The accepted units of `unit`, as a message lists them: "s, ms, us, µs, ns, ps".
std::string accepted_units(std::string_view unit);

// A range a value is expected in, and the unit a value outside it was likely meant
// in (its "did you mean"; empty when there is no likely one).
struct Plausible {
  double lo = 0.0, hi = 0.0;
  std::string_view meant_unit;
};

// Warnings collected while one experiment is read, on this thread: each in the
// form of an input error ("file:line:col: key: ..."), each once, in order.
class ConfigWarnings {
 public:
  ConfigWarnings();  // starts collecting (scopes nest; the innermost collects)
  ~ConfigWarnings();
  ConfigWarnings(const ConfigWarnings&) = delete;
  ConfigWarnings& operator=(const ConfigWarnings&) = delete;

  // Adds to the innermost collector of this thread, if any.
  static void add(std::string warning);

  // The loop period of the scenario being read (0 = none), for the rule that a rate
  // above pi/2 per period aliases in the sampled metrics: set for the scope of one scenario.
  class PeriodScope {
   public:
    explicit PeriodScope(double period_s);
    ~PeriodScope();
    PeriodScope(const PeriodScope&) = delete;
    PeriodScope& operator=(const PeriodScope&) = delete;

   private:
    double outer_;
  };
  static double period();
  const std::vector<std::string>& all() const { return warnings_; }

 private:
  std::vector<std::string> warnings_;
  ConfigWarnings* outer_;
};

}  // namespace poltrack
