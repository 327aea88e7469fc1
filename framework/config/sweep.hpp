// Sweeps: any scalar value in a configuration may be a list of values or a range
//   {from: 1e3, to: 1e5, steps: 5, scale: log}     (scale: linear by default)
// and each such place is a sweep axis; an experiment runs the cartesian product.
//
// Parsing runs with a SweepContext. In discovery mode a list or range met at a
// scalar position is recorded as an axis and its first value is parsed; in
// assignment mode each axis yields the value chosen for the current point, so
// every value of every axis is parsed and validated by the ordinary parsers.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "framework/config/input_error.hpp"

namespace poltrack {

struct SweepAxis {
  std::string path;                // key path of the swept value in the file
  std::vector<Tree> values;        // one scalar node per value
  std::vector<std::string> texts;  // the values as written in outputs
  Mark mark;                       // where the list or range is
  std::string scale = "list";      // "list", or a range's "linear" or "log"
  std::string unit;                // of the swept parameter, from its schema ("" if none)
};

class SweepContext {
 public:
  // A list or a range map at a scalar position?
  static bool is_sweep(const Tree& n);

  // The scalar to parse for the sweep node `n` at `w`; `mark` is set to where
  // errors about that value should point.
  Tree pick(const Tree& n, const Where& w, Mark& mark);

  const std::vector<SweepAxis>& axes() const { return axes_; }
  // Records the unit of the value parsed at `path`, if that value is an axis.
  void note_unit(const std::string& path, const std::string& unit);
  // Records how the current value of the axis at `path` is written in outputs (the
  // number in the option's unit, when it was written with another).
  void note_value(const std::string& path, const std::string& text);
  // Switches to assignment mode with value index choice[i] for axis i.
  void assign(const std::vector<std::size_t>& choice);
  // Number of combinations (product of axis lengths; 1 with no axes; saturated at SIZE_MAX).
  std::size_t combinations() const;
  // The choice vector of combination k (last axis varies fastest).
  std::vector<std::size_t> combination(std::size_t k) const;

 private:
  std::vector<SweepAxis> axes_;
  std::vector<std::size_t> choice_;
  bool assigning_ = false;
};

}  // namespace poltrack
