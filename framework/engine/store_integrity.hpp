// Integrity of a results store, checked whenever a store is reopened (resume,
// export) and by `poltrack repair`. Every stored value is under a checksum:
//   experiment.checksum  a 64-bit hash of the header: the experiment row's other
//               values and every row of sweep_points and strategies, so a changed
//               description of what was run is noticed (no repair can restore it).
// Two checksums are kept with every trial row:
//   checksum    a 64-bit hash of the row's values and its properties, so a stored
//               value changed after the fact is noticed;
//   hist_check  a linear checksum of the trial's own histogram counts: the sum over
//               bins of count × w(kind, bin) mod 2^64, with fixed pseudo-random
//               weights. Merging is addition, so the merged histograms of a
//               (point, strategy) must have the sum of its trials' hist_check; a
//               trial row deleted while the merged counts stayed, or a changed
//               count, breaks the equality.
// Page-level damage is found by SQLite's own quick_check.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace poltrack {

// One value of a row, as SQLite stores it.
struct RowValue {
  enum class Type : std::uint8_t { null, integer, real, text } type = Type::null;
  std::int64_t i = 0;
  double r = 0.0;
  std::string t;
};

// The checksum of a trial row: its values in column order (without the two
// checksum columns), then its properties as (name, value) in name order.
std::uint64_t trial_checksum(const std::vector<RowValue>& row,
                             const std::vector<std::pair<std::string, RowValue>>& properties);

// The checksum of the header: the experiment row but its checksum, then sweep_points and
// strategies in key order, each value tagged with its type.
std::uint64_t header_checksum(sqlite3* db);

// The linear checksum of one histogram's counts.
std::uint64_t histogram_check(const std::string& kind, const std::int64_t* counts, std::size_t bins);

struct TrialCell {
  std::int64_t point = 0, strategy = 0;
  bool operator<(const TrialCell& o) const { return point != o.point ? point < o.point : strategy < o.strategy; }
  bool operator==(const TrialCell&) const = default;
};

struct IntegrityReport {
  std::string page_damage;                 // quick_check's first complaint, "" if none
  bool header_damage = false;              // the header no longer has its checksum
  std::vector<std::int64_t> bad_rows;      // rowids of trial rows whose checksum fails
  std::vector<std::string> bad_row_names;  // "point P, strategy S, trial K" of the first few
  std::vector<TrialCell> bad_cells;        // merged histograms that do not match their trials
  std::int64_t orphan_properties = 0;      // trials with properties but no row
  bool ok() const {
    return page_damage.empty() && !header_damage && bad_rows.empty() && bad_cells.empty() && orphan_properties == 0;
  }
  // Damage a repair cannot mend: only starting afresh helps.
  bool beyond_repair() const { return !page_damage.empty() || header_damage; }
  // "3 trial rows ... ; the merged histograms of ..." for a message.
  std::string describe() const;
};

// Checks a store's pages, every trial row and every (point, strategy)'s merged
// histograms. Throws std::runtime_error for a store that cannot be read at all.
IntegrityReport check_store(sqlite3* db);

// Deletes the damaged trial rows and every trial, property and histogram of the
// damaged cells, in one transaction, so the store holds only verified results; the
// next run recomputes what was dropped (bit for bit). Returns the trials dropped.
std::int64_t repair_store(sqlite3* db, const IntegrityReport& report);

}  // namespace poltrack
