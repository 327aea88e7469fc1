#include "framework/engine/store_integrity.hpp"

#include "framework/core/stop_signal.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <set>

#include "framework/engine/sqlite_statement.hpp"

namespace poltrack {
namespace {

// FNV-1a, 64 bits, over a byte stream.
struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  }
  void value(const RowValue& v) {
    const auto tag = static_cast<std::uint8_t>(v.type);
    bytes(&tag, 1);
    switch (v.type) {
      case RowValue::Type::null:
        break;
      case RowValue::Type::integer:
        bytes(&v.i, sizeof v.i);
        break;
      case RowValue::Type::real: {
        // SQLite may keep an integral REAL as an integer on disk and read -0.0 back as 0.0.
        const double r = v.r == 0.0 ? 0.0 : v.r;
        bytes(&r, sizeof r);
        break;
      }
      case RowValue::Type::text: {
        const std::uint64_t n = v.t.size();
        bytes(&n, sizeof n);
        bytes(v.t.data(), v.t.size());
        break;
      }
    }
  }
};

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

RowValue value_of(const Statement& q, int c) {
  RowValue v;
  switch (q.type(c)) {
    case SQLITE_INTEGER:
      v.type = RowValue::Type::integer;
      v.i = q.integer(c);
      break;
    case SQLITE_FLOAT:
      v.type = RowValue::Type::real;
      v.r = q.real(c);
      break;
    case SQLITE_NULL:
      break;
    default:
      v.type = RowValue::Type::text;
      v.t = q.text(c);
  }
  return v;
}

struct TrialId {
  std::int64_t point, strategy, trial;
  auto operator<=>(const TrialId&) const = default;
};
using Properties = std::map<TrialId, std::vector<std::pair<std::string, RowValue>>>;

// The store's file, as messages name it.
std::string store_file(sqlite3* db) {
  const char* f = sqlite3_db_filename(db, "main");
  return f && *f ? std::string(f) : std::string("the results store");
}

Properties read_properties(sqlite3* db) {
  Properties out;
  Statement q(db,
              "SELECT point, strategy, trial, name, value FROM trial_properties ORDER BY point, strategy, trial, name");
  while (q.step()) out[{q.integer(0), q.integer(1), q.integer(2)}].emplace_back(q.text(3), value_of(q, 4));
  return out;
}

void check_pages(sqlite3* db, IntegrityReport& r) {
  Statement q(db, "PRAGMA quick_check(1)");
  if (!q.step() || q.text(0) == "ok") return;
  std::string text = q.text(0);
  std::replace(text.begin(), text.end(), '\n', ' ');  // one line in a message
  const std::string noise = "*** in database main *** ";
  if (text.rfind(noise, 0) == 0) text.erase(0, noise.size());
  r.page_damage = text;
}

// Checks every row's checksum; returns the sum of hist_check per cell.
// The index of the query's column `name`, -1 without one.
int column_named(const Statement& q, std::string_view name) {
  for (int c = 0; c < q.columns(); ++c)
    if (q.name(c) == name) return c;
  return -1;
}

// A row whose checksum fails: its rowid, and the first three by their key.
void note_bad_row(IntegrityReport& r, std::int64_t rowid, const TrialId& id) {
  r.bad_rows.push_back(rowid);
  if (r.bad_row_names.size() < 3)
    r.bad_row_names.push_back(fmt::format("point {}, strategy {}, trial {}", id.point, id.strategy, id.trial));
}

std::map<TrialCell, std::uint64_t> check_rows(sqlite3* db, IntegrityReport& r) {
  const Properties props = read_properties(db);
  std::map<TrialCell, std::uint64_t> sums;
  std::set<TrialId> seen;
  Statement q(db, "SELECT rowid, * FROM trials");
  const int c_sum = column_named(q, "checksum"), c_hist = column_named(q, "hist_check");
  if (c_sum < 0 || c_hist < 0)
    throw StoreError(fmt::format("{}: the trials table has no checksum columns", store_file(db)));
  static const std::vector<std::pair<std::string, RowValue>> none;
  for (std::int64_t n = 1; q.step(); ++n) {
    // A large store takes a while: a signal stops the check (it changes nothing).
    if (n % 4096 == 0)
      throw_if_stopped(fmt::format("{}: its check stopped before its end; nothing was changed", store_file(db)));
    std::vector<RowValue> row;
    for (int c = 1; c < q.columns(); ++c)
      if (c != c_sum && c != c_hist) row.push_back(value_of(q, c));
    const TrialId id{q.integer(1), q.integer(2), q.integer(3)};
    seen.insert(id);
    const auto it = props.find(id);
    if (static_cast<std::uint64_t>(q.integer(c_sum)) != trial_checksum(row, it == props.end() ? none : it->second))
      note_bad_row(r, q.integer(0), id);
    sums[{id.point, id.strategy}] += static_cast<std::uint64_t>(q.integer(c_hist));
  }
  for (const auto& [id, list] : props)
    if (!seen.count(id)) ++r.orphan_properties;
  return sums;
}

// Hashes every row of a query, but the column named `skip`.
void hash_rows(sqlite3* db, const char* sql, std::string_view skip, Hasher& h) {
  Statement q(db, sql);
  while (q.step()) {
    for (int c = 0; c < q.columns(); ++c)
      if (q.name(c) != skip) h.value(value_of(q, c));
    h.value(RowValue{RowValue::Type::text, 0, 0.0, "\n"});  // rows stay apart
  }
}

}  // namespace

std::uint64_t header_checksum(sqlite3* db) {
  Hasher h;
  hash_rows(db, "SELECT * FROM experiment", "checksum", h);
  hash_rows(db, "SELECT * FROM sweep_points ORDER BY point", "", h);
  hash_rows(db, "SELECT * FROM strategies ORDER BY point, strategy", "", h);
  return h.h;
}

std::uint64_t trial_checksum(const std::vector<RowValue>& row,
                             const std::vector<std::pair<std::string, RowValue>>& properties) {
  Hasher h;
  for (const RowValue& v : row) h.value(v);
  for (const auto& [name, v] : properties) {
    h.value(RowValue{RowValue::Type::text, 0, 0.0, name});
    h.value(v);
  }
  return h.h;
}

std::uint64_t histogram_check(const std::string& kind, const std::int64_t* counts, std::size_t bins) {
  Hasher k;
  k.bytes(kind.data(), kind.size());
  std::uint64_t sum = 0;
  for (std::size_t b = 0; b < bins; ++b)
    if (counts[b] != 0) sum += static_cast<std::uint64_t>(counts[b]) * splitmix64(k.h + b);
  return sum;
}

std::string IntegrityReport::describe() const {
  std::vector<std::string> parts;
  if (!page_damage.empty()) parts.push_back("SQLite finds damaged pages (" + page_damage + ")");
  if (header_damage)
    parts.push_back("its header (the experiment, sweep_points and strategies tables) no longer holds what was written");
  if (!bad_rows.empty())
    parts.push_back(fmt::format("{} trial row(s) no longer hold the values written ({}{})", bad_rows.size(),
                                fmt::join(bad_row_names, "; "), bad_rows.size() > bad_row_names.size() ? "; ..." : ""));
  if (!bad_cells.empty()) {
    std::vector<std::string> cells;
    for (std::size_t i = 0; i < bad_cells.size() && i < 3; ++i)
      cells.push_back(fmt::format("point {}, strategy {}", bad_cells[i].point, bad_cells[i].strategy));
    parts.push_back(fmt::format("the merged histograms of {} (point, strategy) do not match its trial rows ({}{})",
                                bad_cells.size(), fmt::join(cells, "; "), bad_cells.size() > 3 ? "; ..." : ""));
  }
  if (orphan_properties > 0) parts.push_back(fmt::format("{} trial(s) have properties but no row", orphan_properties));
  return fmt::format("{}", fmt::join(parts, "; "));
}

IntegrityReport check_store(sqlite3* db) {
  IntegrityReport r;
  check_pages(db, r);
  if (!r.page_damage.empty()) return r;  // rows read from damaged pages prove nothing
  {
    Statement q(db, "SELECT checksum FROM experiment");
    r.header_damage = !q.step() || static_cast<std::uint64_t>(q.integer(0)) != header_checksum(db);
  }
  const std::map<TrialCell, std::uint64_t> rows = check_rows(db, r);
  std::map<TrialCell, std::uint64_t> merged;
  Statement q(db, "SELECT point, strategy, kind, counts FROM histograms");
  while (q.step()) {
    std::size_t n = 0;
    const void* b = q.blob(3, n);
    std::vector<std::int64_t> counts(n / sizeof(std::int64_t));
    if (n) std::memcpy(counts.data(), b, counts.size() * sizeof(std::int64_t));
    merged[{q.integer(0), q.integer(1)}] += histogram_check(q.text(2), counts.data(), counts.size());
  }
  std::set<TrialCell> cells;
  for (const auto& [c, s] : rows) cells.insert(c);
  for (const auto& [c, s] : merged) cells.insert(c);
  for (const TrialCell& c : cells) {
    const auto a = rows.find(c);
    const auto b = merged.find(c);
    if ((a == rows.end() ? 0 : a->second) != (b == merged.end() ? 0 : b->second)) r.bad_cells.push_back(c);
  }
  return r;
}

std::int64_t repair_store(sqlite3* db, const IntegrityReport& report) {
  // A damaged row's histogram counts are inside its cell's merged counts and cannot
  // be taken out alone: its whole cell goes.
  std::set<TrialCell> cells(report.bad_cells.begin(), report.bad_cells.end());
  {
    Statement q(db, "SELECT point, strategy FROM trials WHERE rowid = ?");
    for (std::int64_t id : report.bad_rows) {
      q.bind(1, id);
      if (q.step()) cells.insert({q.integer(0), q.integer(1)});
      q.reset();
    }
  }
  std::int64_t dropped = 0;
  auto exec = [&](const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "unknown error";
      sqlite3_free(err);
      throw StoreError("results store: " + msg);
    }
  };
  exec("BEGIN");
  try {
    Statement count(db, "SELECT count(*) FROM trials WHERE point = ? AND strategy = ?");
    for (const char* table : {"trials", "trial_properties", "histograms"}) {
      Statement del(db, fmt::format("DELETE FROM {} WHERE point = ? AND strategy = ?", table));
      for (const TrialCell& c : cells) {
        if (std::string_view(table) == "trials") {
          count.bind(1, c.point).bind(2, c.strategy);
          if (count.step()) dropped += count.integer(0);
          count.reset();
        }
        del.bind(1, c.point).bind(2, c.strategy);
        del.run();
      }
    }
    exec(
        "DELETE FROM trial_properties WHERE NOT EXISTS (SELECT 1 FROM trials t WHERE t.point = "
        "trial_properties.point AND t.strategy = trial_properties.strategy AND t.trial = trial_properties.trial)");
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  return dropped;
}

}  // namespace poltrack
