// Sweeps: any scalar value in a configuration may be a list of values or a range
//   {from: 1e3, to: 1e5, steps: 5, scale: log}     (scale: linear by default)
// and each such place is a sweep axis; an experiment runs the cartesian product.
//
// A sweep is read in two passes. Discovery parses a section once with a
// SweepDiscovery alive: a list or range met where a parser reads a scalar becomes an
// axis, and its first value is parsed. Each point then substitutes its values into
// the section's trees (an explicit list of SweepAssignments) and parses the result
// with the ordinary parsers, which know nothing of sweeps: what a point parses is
// what its trees hold, and every value of every axis is checked as any value is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "framework/config/input_error.hpp"

namespace poltrack {

struct Entry;  // config/schema.hpp

struct SweepAxis {
  std::string path;                // key path of the swept value in the file
  std::uint64_t node = 0;          // the list or range (Tree::id), where each point puts its value
  std::vector<Tree> values;        // one scalar node per value
  std::vector<std::string> texts;  // the values as written in outputs
  Mark mark;                       // where the list or range is
  std::string scale = "list";      // "list", or a range's "linear" or "log"
  std::string unit;                // of the swept parameter, from its schema ("" if none)
};

// A list or a range map, where a scalar is read?
bool is_sweep(const Tree& n);

// Records the axes met while it is alive on this thread (the innermost one records).
class SweepDiscovery {
 public:
  SweepDiscovery();
  ~SweepDiscovery();
  SweepDiscovery(const SweepDiscovery&) = delete;
  SweepDiscovery& operator=(const SweepDiscovery&) = delete;

  // The discovery alive on this thread, or nullptr.
  static SweepDiscovery* active();

  // The value to parse in place of the sweep `n` at `w` (its first); records the axis.
  // `mark` is set to where errors about that value should point.
  Tree first_value(const Tree& n, const Where& w, Mark& mark);
  // The option at the sweep `n` is a number (or an integer) in `unit`: the axis takes the
  // unit, and its values written with another unit are written in outputs in this one.
  void note_unit(const Tree& n, const std::string& unit, bool integer);

  const std::vector<SweepAxis>& axes() const { return axes_; }

  // Where a list is read as a list (an SOP, a list of names, a range's own keys), its
  // items are not sweeps: no discovery records while a Pause is alive.
  class Pause {
   public:
    Pause();
    ~Pause();
    Pause(const Pause&) = delete;
    Pause& operator=(const Pause&) = delete;

   private:
    SweepDiscovery* paused_;
  };

 private:
  std::vector<SweepAxis> axes_;
  SweepDiscovery* outer_;
};

// One point's value of one axis: the list or range `node` reads as `value`.
struct SweepAssignment {
  std::uint64_t node = 0;
  Tree value;
};

// Number of combinations (product of axis lengths; 1 with no axes; saturated at SIZE_MAX).
std::size_t combinations(const std::vector<SweepAxis>& axes);
// The value index per axis of combination k (last axis varies fastest).
std::vector<std::size_t> combination(const std::vector<SweepAxis>& axes, std::size_t k);
// The assignments of that combination.
std::vector<SweepAssignment> assignments(const std::vector<SweepAxis>& axes, const std::vector<std::size_t>& choice);

// `t` with every assigned list or range replaced by its value.
Tree assigned(const Tree& t, const std::vector<SweepAssignment>& values);
std::vector<Entry> assigned(const std::vector<Entry>& entries, const std::vector<SweepAssignment>& values);

}  // namespace poltrack
