#include "framework/engine/store.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <system_error>
#include <thread>

#include <limits>
#include "framework/engine/revision.hpp"
#include "framework/engine/sqlite_statement.hpp"
#include "framework/engine/store_integrity.hpp"
#include "framework/engine/trial_columns.hpp"

namespace poltrack {
namespace fs = std::filesystem;

namespace {

// Beyond any trial index a configuration allows (trials and max_trials are at most 10^9).
constexpr std::int64_t kMaxTrialIndex = 1000000000;

constexpr int kSchemaVersion = 8;  // raised whenever a table changes: a store of another version is refused

// Every refused opening says it one way: "<store>: <what is wrong>[; <what to do>]".
StoreError refusal(const fs::path& file, const std::string& what, const std::string& advice,
                   ErrorCategory category = ErrorCategory::failed_precondition) {
  return StoreError(fmt::format("{}: {}{}{}", file.string(), what, advice.empty() ? "" : "; ", advice), category);
}

using Connection = std::unique_ptr<sqlite3, int (*)(sqlite3*)>;

// An existing store, opened for reading (or writing) by a command that does not run
// trials; `missing` says what is not there when it is not.
Connection open_existing(const fs::path& file, int flags, const std::string& missing) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw StoreError(missing, ErrorCategory::bad_input);
  sqlite3* db = nullptr;
  const int status = sqlite3_open_v2(file.c_str(), &db, flags, nullptr);
  Connection hold(db, &sqlite3_close);
  if (status != SQLITE_OK) throw refusal(file, "cannot open the store", "");
  sqlite3_busy_timeout(db, 5000);
  return hold;
}

// What a run is told to do with a store it may not reuse.
constexpr const char* kRunAdvice = "use --force to replace it or --out for another folder";
constexpr const char* kRunAdviceForResults = "use --force to replace them or --out for another folder";

// The store's schema is this build's; `advice` ends the message if not. A database
// without the experiment row (or without its table) is not a store of this version.
void check_schema(sqlite3* db, const fs::path& file, const std::string& advice) {
  std::int64_t version = 0;
  try {
    Statement v(db, "SELECT schema_version FROM experiment");
    if (!v.step()) throw refusal(file, "the store is corrupt (no experiment row)", advice, ErrorCategory::internal);
    version = v.integer(0);
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception&) {
    throw refusal(file, "not a results store of this poltrack version", advice);
  }
  if (version != kSchemaVersion)
    throw refusal(
        file,
        fmt::format("written by another version of poltrack (store schema {}, this is {})", version, kSchemaVersion),
        advice);
}

// What a reopened store says it holds.
struct HeldRun {
  std::string identity, name, revision;
  Shard shard;
};

HeldRun read_held_run(sqlite3* db, const fs::path& file) {
  Statement q(db, "SELECT identity, name, code_revision, shard_index, shard_count FROM experiment");
  if (!q.step()) throw refusal(file, "the store is corrupt (no experiment row)", "", ErrorCategory::internal);
  return {q.text(0), q.text(1), q.text(2), {q.integer(3), q.integer(4)}};
}

void check_build(const HeldRun& held, const fs::path& file) {
  if (held.revision != git_revision())
    throw refusal(file,
                  fmt::format("holds results of another poltrack build (revision {}; this is {}), which are not "
                              "mixed with this build's",
                              held.revision, git_revision()),
                  kRunAdviceForResults);
}

void check_configuration(const HeldRun& held, const fs::path& file, const ExperimentConfig& cfg, const Shard& shard) {
  if (held.identity == cfg.identity && !(held.shard == shard))
    throw refusal(file,
                  fmt::format("holds the results of {} of this configuration; this run is {}", shard_text(held.shard),
                              shard_text(shard)),
                  kRunAdviceForResults);
  if (held.identity != cfg.identity)
    throw refusal(file,
                  fmt::format("holds results of another configuration (experiment '{}', identity {}; this one is {})",
                              held.name, held.identity, cfg.identity),
                  kRunAdviceForResults);
}

// The trials table's columns before its checksums, as `name TYPE [NOT NULL]`, or their
// names alone: each joined by ", ".
std::string trial_columns(const MetricTable& metrics, bool with_types) {
  std::string s;
  StoredTrial none;
  visit_trial_columns(none, metrics, [&](std::string_view name, const auto& field, bool nullable = false) {
    s += fmt::format("{}{}", s.empty() ? "" : ", ", name);
    if (with_types) s += fmt::format(" {}{}", sql_type<std::decay_t<decltype(field)>>(), nullable ? "" : " NOT NULL");
  });
  return s;
}

std::string estimated_json(const std::vector<StageParams>& est) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& p : est) {
    nlohmann::json stage = nlohmann::json::array();
    visit_fields(p, [&](const auto&, double v) { stage.push_back(v); });
    j.push_back(std::move(stage));
  }
  return j.dump();
}

std::vector<StageParams> estimated_from(const std::string& text) {
  std::vector<StageParams> out;
  for (const auto& a : nlohmann::json::parse(text)) {
    StageParams& p = out.emplace_back();
    std::size_t i = 0;
    visit_fields(p, [&](const auto&, double& v) { v = a.at(i++).get<double>(); });
  }
  return out;
}

// Where the configuration file is, for `poltrack merge` to resolve what it names.
std::string absolute_config_path(const ExperimentConfig& cfg) {
  std::error_code ec;
  const fs::path path = cfg.file.empty() ? fs::path() : fs::absolute(cfg.file, ec);
  return ec ? cfg.file : path.string();
}

void remove_store_files(const fs::path& file) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(file.string() + suffix, ec);
}

}  // namespace

void ResultStore::remove_files(const fs::path& dir) { remove_store_files(file_in(dir)); }

bool TrialKeySet::insert(const TrialKey& k) {
  std::bitset<kPageBits>& page = pages_[page_of(k)];
  const std::size_t b = bit_of(k);
  if (page[b]) return false;
  page[b] = true;
  ++size_;
  return true;
}

void ResultStore::exec(const char* sql) {
  if (const int status = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr); status != SQLITE_OK)
    throw Statement::failure(db_, status);
}

RepairReport repair_results(const fs::path& dir) {
  const fs::path file = ResultStore::file_in(dir);
  const Connection hold =
      open_existing(file, SQLITE_OPEN_READWRITE, fmt::format("{}: no results store to repair", file.string()));
  sqlite3* db = hold.get();
  check_schema(db, file, "nothing repaired");
  RepairReport out;
  out.found = check_store(db);
  if (!out.found.page_damage.empty())
    throw refusal(file,
                  fmt::format("SQLite finds damaged pages ({}), which no repair can trust", out.found.page_damage),
                  "start afresh with --force");
  if (out.found.header_damage)
    throw refusal(file, out.found.describe() + ", which no repair can restore", "start afresh with --force");
  if (out.found.ok()) return out;
  out.dropped = repair_store(db, out.found);
  if (const IntegrityReport after = check_store(db); !after.ok())
    throw refusal(file, "still damaged after the repair: " + after.describe(), "", ErrorCategory::internal);
  return out;
}

StoreHeader read_store_header(const fs::path& dir) {
  StoreHeader h;
  h.file = ResultStore::file_in(dir);
  const Connection hold = open_existing(h.file, SQLITE_OPEN_READONLY,
                                        fmt::format("{}: no results store (results.sqlite) there", dir.string()));
  sqlite3* db = hold.get();
  check_schema(db, h.file, "");
  Statement q(db,
              "SELECT name, identity, config_json, code_revision, config_text, config_path, shard_index, "
              "shard_count FROM experiment");
  if (!q.step()) throw refusal(h.file, "the store is corrupt (no experiment row)", "");
  h.experiment = q.text(0);
  h.identity = q.text(1);
  h.config_json = q.text(2);
  h.revision = q.text(3);
  h.config_text = q.text(4);
  h.config_path = q.text(5);
  h.shard = {q.integer(6), q.integer(7)};
  return h;
}

std::string shard_text(const Shard& s) {
  return s.whole() ? std::string("the whole work list") : fmt::format("shard {}/{}", s.index, s.count);
}

ResultStore::ResultStore(const fs::path& dir, const ExperimentConfig& cfg, bool replace, const Shard& shard)
    : file_(file_in(dir)),
      shard_(shard),
      metrics_(cfg.recovery),
      kinds_(histogram_kinds(cfg.recovery)),
      finished_(shard) {
  if (replace) remove_store_files(file_);
  fs::create_directories(dir);
  open_connection();
  try {
    const bool exists = holds_experiment();
    if (!exists) refuse_foreign_database();  // before anything is changed in it
    // WAL with synchronous=NORMAL: a commit survives a killed process (not
    // necessarily a power cut), at a fraction of the cost of a full sync.
    exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
    if (exists)
      reopen(dir, cfg);
    else
      create(cfg);
    load_finished();
    load_histograms(cfg);
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

void ResultStore::open_connection() {
  if (sqlite3_open_v2(file_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(fmt::format("{}: {}", file_.string(), msg));
  }
  sqlite3_busy_timeout(db_, 5000);
}

bool ResultStore::holds_experiment() const {
  Statement q(db_, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='experiment'");
  return q.step() && q.integer(0) > 0;
}

// A store a run reuses: of this schema (alone first: the other columns are this
// schema's), build, configuration and shard, and undamaged.
void ResultStore::reopen(const fs::path& dir, const ExperimentConfig& cfg) {
  check_schema(db_, file_, kRunAdvice);
  const HeldRun held = read_held_run(db_, file_);
  check_build(held, file_);
  check_configuration(held, file_, cfg, shard_);
  check_integrity(dir);
  follow_latest_run(cfg);
}

// Whatever a reused store holds must still be what was written.
void ResultStore::check_integrity(const fs::path& dir) const {
  const IntegrityReport damage = check_store(db_);
  if (damage.ok()) return;
  throw refusal(file_, "the store is damaged: " + damage.describe(),
                damage.beyond_repair() ? std::string("start afresh with --force")
                                       : fmt::format("`poltrack repair {}` drops the damaged trials (the next run "
                                                     "recomputes them), --force starts afresh",
                                                     dir.string()));
}

// A resume may change what the identity leaves out (trials, traces, the text that says
// so): the header follows the latest run, as poltrack merge reads it.
void ResultStore::follow_latest_run(const ExperimentConfig& cfg) {
  Statement u(db_, "UPDATE experiment SET config_json = ?, config_text = ?, config_path = ?");
  u.bind(1, cfg.normalized.dump()).bind(2, cfg.source).bind(3, absolute_config_path(cfg));
  u.run();
  seal_header();
}

void ResultStore::load_finished() {
  Statement q(db_, "SELECT point, strategy, trial FROM trials");
  while (q.step()) {
    const TrialKey k{static_cast<std::int32_t>(q.integer(0)), static_cast<std::int32_t>(q.integer(1)), q.integer(2)};
    if (k.trial < 0 || k.trial >= kMaxTrialIndex || !shard_.holds(k))
      throw StoreError(fmt::format("{}: the store is corrupt (trial index {}{})", file_.string(), k.trial,
                                   shard_.holds(k) ? "" : fmt::format(", not of {}", shard_text(shard_))));
    finished_.insert(k);
  }
}

void ResultStore::load_histograms(const ExperimentConfig& cfg) {
  for (std::int32_t p = 0; p < cfg.point_count(); ++p)
    for (std::int32_t s = 0; s < cfg.strategy_count(p); ++s) hist_[{p, s}];
  const auto corrupt = [&](const std::string& what) {
    return StoreError(fmt::format("{}: the store is corrupt ({})", file_.string(), what));
  };
  Statement q(db_, "SELECT point, strategy, kind, counts FROM histograms");
  while (q.step()) {
    const auto it = hist_.find({static_cast<std::int32_t>(q.integer(0)), static_cast<std::int32_t>(q.integer(1))});
    if (it == hist_.end()) throw corrupt("histogram");
    const std::string kind = q.text(2);
    const auto k = std::find(kinds_.begin(), kinds_.end(), kind);
    if (k == kinds_.end()) throw corrupt(fmt::format("histogram kind '{}'", kind));
    std::size_t n = 0;
    const void* bytes = q.blob(3, n);
    it->second.visit([&](std::size_t index, auto& h) {
      if (index != static_cast<std::size_t>(k - kinds_.begin())) return;
      if (n != sizeof(std::int64_t) * h.counts().size()) throw corrupt(fmt::format("histogram '{}'", kind));
      std::memcpy(h.counts().data(), bytes, n);
    });
  }
}

ResultStore::~ResultStore() {
  wait_for_checkpoint();
  if (db_) sqlite3_close(db_);
}

void ResultStore::check_cell(const TrialKey& k) const {
  if (!hist_.count({k.point, k.strategy}))
    throw StoreError(
        fmt::format("{}: the store is corrupt (a trial of point {}, strategy {}, which the "
                    "configuration does not have)",
                    file_.string(), k.point, k.strategy));
}

void ResultStore::checkpoint_in_background() {
  wait_for_checkpoint();
  try {
    checkpoint_ = std::thread(checkpoint, file_);
  } catch (const std::system_error&) {
    // No thread to be had: closing the store checkpoints instead.
  }
}

void ResultStore::checkpoint(const std::filesystem::path& file) {
  // A failure here loses nothing: closing the store checkpoints whatever is left.
  // The connection reads the schema first, or it has not yet seen that the store
  // is in WAL mode and has nothing to checkpoint.
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK &&
      sqlite3_exec(db, "SELECT count(*) FROM experiment", nullptr, nullptr, nullptr) == SQLITE_OK)
    sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  sqlite3_close(db);
}

void ResultStore::seal_header() {
  Statement u(db_, "UPDATE experiment SET checksum = ?");
  u.bind(1, static_cast<std::int64_t>(header_checksum(db_)));
  u.run();
}

void ResultStore::refuse_foreign_database() {
  Statement q(db_, "SELECT count(*) FROM sqlite_master");
  if (q.step() && q.integer(0) > 0)
    throw refusal(file_, "is an SQLite database but not a poltrack results store",
                  "give another results folder with --out");
}

void ResultStore::create(const ExperimentConfig& cfg) {
  exec("BEGIN");
  exec(R"(CREATE TABLE experiment(
            name TEXT NOT NULL, identity TEXT NOT NULL, config_json TEXT NOT NULL,
            schema_version INTEGER NOT NULL, created_utc TEXT NOT NULL, code_revision TEXT NOT NULL,
            histogram_min_log2 INTEGER NOT NULL, histogram_bins_per_octave INTEGER NOT NULL,
            histogram_bins INTEGER NOT NULL, shard_index INTEGER NOT NULL, shard_count INTEGER NOT NULL,
            config_text TEXT NOT NULL, config_path TEXT NOT NULL, checksum INTEGER NOT NULL);
          CREATE TABLE sweep_points(point INTEGER PRIMARY KEY, variant TEXT NOT NULL,
            axes_json TEXT NOT NULL, periods INTEGER NOT NULL, period_s REAL NOT NULL);
          CREATE TABLE strategies(point INTEGER NOT NULL, strategy INTEGER NOT NULL,
            label TEXT NOT NULL, name TEXT NOT NULL, oracle INTEGER NOT NULL,
            axes_json TEXT NOT NULL, params_json TEXT NOT NULL, PRIMARY KEY(point, strategy));
          CREATE TABLE histograms(point INTEGER NOT NULL, strategy INTEGER NOT NULL,
            kind TEXT NOT NULL, counts BLOB NOT NULL, PRIMARY KEY(point, strategy, kind));
          CREATE TABLE trial_properties(point INTEGER NOT NULL, strategy INTEGER NOT NULL,
            trial INTEGER NOT NULL, name TEXT NOT NULL, value REAL,
            PRIMARY KEY(point, strategy, trial, name));)");
  exec(fmt::format("CREATE TABLE trials({}, checksum INTEGER NOT NULL, hist_check INTEGER NOT NULL, "
                   "PRIMARY KEY(point, strategy, trial))",
                   trial_columns(metrics_, true))
           .c_str());
  {
    Statement q(db_, "INSERT INTO experiment VALUES(?,?,?,?,strftime('%Y-%m-%dT%H:%M:%SZ','now'),?,?,?,?,?,?,?,?,0)");
    q.bind(1, cfg.experiment).bind(2, cfg.identity).bind(3, cfg.normalized.dump());
    q.bind(4, std::int64_t{kSchemaVersion}).bind(5, std::string(git_revision()));
    q.bind(6, std::int64_t{ErrorHistogram::kMinExp});
    q.bind(7, std::int64_t{16}).bind(8, std::int64_t{ErrorHistogram::kBins});
    q.bind(9, shard_.index).bind(10, shard_.count);
    q.bind(11, cfg.source).bind(12, absolute_config_path(cfg));
    q.run();
  }
  Statement insert_point(db_, "INSERT INTO sweep_points VALUES(?,?,?,?,?)");
  Statement insert_strategy(db_, "INSERT INTO strategies VALUES(?,?,?,?,?,?,?)");
  for (std::size_t p = 0; p < cfg.points.size(); ++p) {
    const SweepPoint& pt = cfg.points[p];
    nlohmann::json axes = nlohmann::json::object();
    for (const auto& a : pt.axes) axes[a.axis] = a.value;
    insert_point.bind(1, static_cast<std::int64_t>(p)).bind(2, pt.variant).bind(3, axes.dump());
    insert_point.bind(4, pt.clock.periods).bind(5, pt.clock.period_s);
    insert_point.run();
    for (std::size_t s = 0; s < pt.strategies.size(); ++s) {
      const StrategySpec& st = pt.strategies[s];
      nlohmann::json sa = nlohmann::json::object();
      for (const auto& a : st.axes) sa[a.axis] = a.value;
      insert_strategy.bind(1, static_cast<std::int64_t>(p)).bind(2, static_cast<std::int64_t>(s)).bind(3, st.label);
      insert_strategy.bind(4, st.name)
          .bind(5, std::int64_t{st.built.oracle})
          .bind(6, sa.dump())
          .bind(7, to_json(st.built.params).dump());
      insert_strategy.run();
    }
  }
  seal_header();
  exec("COMMIT");
}

// The row's values as SQLite will hold them (NaN as NULL), in column order.
std::pair<std::uint64_t, std::uint64_t> ResultStore::checksums(const TrialResult& r,
                                                               const std::string& estimated) const {
  auto real = [](double v) { return std::isnan(v) ? RowValue{} : RowValue{RowValue::Type::real, 0, v, {}}; };
  std::vector<RowValue> row;
  visit_trial_columns(r, metrics_, [&](std::string_view, const auto& field, bool = false) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, std::vector<StageParams>>)
      row.push_back(RowValue{RowValue::Type::text, 0, 0.0, estimated});
    else if constexpr (std::is_floating_point_v<Field>)
      row.push_back(real(field));
    else
      row.push_back(RowValue{RowValue::Type::integer, std::int64_t{field}, 0.0, {}});
  });
  std::vector<std::pair<std::string, RowValue>> props;
  for (const auto& [name, value] : r.properties) props.emplace_back(name, real(value));
  std::sort(props.begin(), props.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::uint64_t hist = 0;
  r.histograms.visit([&](std::size_t kind, const auto& h) {
    hist += histogram_check(kinds_[kind], h.counts().data(), h.counts().size());
  });
  return {trial_checksum(row, props), hist};
}

void ResultStore::write_cell(Statement& insert, const Cell& cell, const TrialHistograms& h) const {
  h.visit([&](std::size_t kind, const auto& x) {
    insert.bind(1, std::int64_t{cell.first}).bind(2, std::int64_t{cell.second}).bind(3, kinds_[kind]);
    insert.bind_blob(4, x.counts().data(), sizeof(std::int64_t) * x.counts().size());
    insert.run();
  });
}

void ResultStore::commit(const std::vector<TrialResult>& batch) {
  if (batch.empty()) return;
  std::string sql = "INSERT INTO trials VALUES(?,?";  // and the checksums
  visit_trial_columns(batch.front(), metrics_, [&](std::string_view, const auto&, bool = false) { sql += ",?"; });
  sql += ")";
  // Merged counts of the touched cells, applied to hist_ only if the transaction commits.
  std::map<Cell, TrialHistograms> merged;
  exec("BEGIN");
  try {
    Statement q(db_, sql);
    Statement insert_property(db_, "INSERT INTO trial_properties VALUES(?,?,?,?,?)");
    for (const TrialResult& r : batch) {
      if (finished_.contains(r.key)) continue;
      for (const auto& [name, value] : r.properties) {
        insert_property.bind(1, std::int64_t{r.key.point}).bind(2, std::int64_t{r.key.strategy}).bind(3, r.key.trial);
        insert_property.bind(4, name).bind(5, value);
        insert_property.run();
      }
      const std::string estimated = estimated_json(r.estimated);
      int column = 1;
      visit_trial_columns(r, metrics_, [&](std::string_view, const auto& field, bool = false) {
        using Field = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<Field, std::vector<StageParams>>)
          q.bind(column++, estimated);
        else if constexpr (std::is_floating_point_v<Field>)
          q.bind(column++, field);
        else
          q.bind(column++, std::int64_t{field});
      });
      const auto [checksum, hist_check] = checksums(r, estimated);
      q.bind(column, static_cast<std::int64_t>(checksum)).bind(column + 1, static_cast<std::int64_t>(hist_check));
      q.run();
      const Cell cell{r.key.point, r.key.strategy};
      auto it = merged.find(cell);
      if (it == merged.end()) it = merged.emplace(cell, hist_.at(cell)).first;
      it->second.merge(r.histograms);
    }
    Statement insert_histogram(db_, "INSERT OR REPLACE INTO histograms VALUES(?,?,?,?)");
    for (const auto& [cell, h] : merged) write_cell(insert_histogram, cell, h);
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  for (auto& [cell, h] : merged) hist_[cell] = h;
  for (const TrialResult& r : batch) finished_.insert(r.key);
}

void ResultStore::absorb(const ResultStore& shard) {
  {
    Statement a(db_, "ATTACH DATABASE ? AS shard");
    a.bind(1, shard.file_.string());
    a.run();
  }
  std::map<Cell, TrialHistograms> merged = hist_;
  try {
    exec("BEGIN");
    // In the shard's row order: a trial's properties are read back in it.
    exec(
        "INSERT INTO main.trials SELECT * FROM shard.trials ORDER BY rowid; "
        "INSERT INTO main.trial_properties SELECT * FROM shard.trial_properties ORDER BY rowid");
    Statement insert_histogram(db_, "INSERT OR REPLACE INTO main.histograms VALUES(?,?,?,?)");
    for (auto& [cell, h] : merged) {
      const auto it = shard.hist_.find(cell);
      if (it == shard.hist_.end()) continue;
      h.merge(it->second);
      write_cell(insert_histogram, cell, h);
    }
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_exec(db_, "DETACH DATABASE shard", nullptr, nullptr, nullptr);
    throw;
  }
  hist_ = std::move(merged);
  {
    Statement q(db_, "SELECT point, strategy, trial FROM shard.trials");
    while (q.step())
      finished_.insert(
          {static_cast<std::int32_t>(q.integer(0)), static_cast<std::int32_t>(q.integer(1)), q.integer(2)});
  }
  exec("DETACH DATABASE shard");
}

ResultStore::TrialReader::TrialReader(const ResultStore& store, std::int32_t point)
    : store_(store),
      file_(store.file_),
      point_(point),
      trials_(std::make_unique<Statement>(store.db_,
                                          fmt::format("SELECT {} FROM trials WHERE point = ? ORDER BY strategy, trial",
                                                      trial_columns(store.metrics_, false)))),
      // Properties in one pass over the point's rows, alongside the ordered trials.
      properties_(std::make_unique<Statement>(store.db_,
                                              "SELECT strategy, trial, name, value FROM trial_properties WHERE "
                                              "point = ? ORDER BY strategy, trial, rowid")) {
  trials_->bind(1, std::int64_t{point});
  properties_->bind(1, std::int64_t{point});
  property_ = properties_->step();
}

ResultStore::TrialReader::~TrialReader() = default;

bool ResultStore::TrialReader::next(StoredTrial& t) {
  auto corrupt = [&] {
    return StoreError(fmt::format("{}: the store is corrupt (a property of a trial it does not hold)", file_.string()));
  };
  Statement& q = *trials_;
  if (!q.step()) {
    if (property_) throw corrupt();
    return false;
  }
  int column = 0;
  visit_trial_columns(t, store_.metrics_, [&](std::string_view, auto& field, bool = false) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, std::vector<StageParams>>)
      field = estimated_from(q.text(column++));
    else if constexpr (std::is_floating_point_v<Field>)
      field = q.real(column++);
    else if constexpr (std::is_same_v<Field, bool>)
      field = q.integer(column++) != 0;
    else
      field = static_cast<Field>(q.integer(column++));
  });
  store_.check_cell(t.key);
  t.properties.clear();
  for (Statement& properties = *properties_; property_; property_ = properties.step()) {
    const TrialKey k{point_, static_cast<std::int32_t>(properties.integer(0)), properties.integer(1)};
    if (k < t.key) throw corrupt();
    if (!(k == t.key)) break;
    t.properties.emplace_back(properties.text(2), properties.real(3));
  }
  return true;
}

void ResultStore::for_each_trial(std::int32_t point, const std::function<void(const StoredTrial&)>& visit) const {
  TrialReader reader(*this, point);
  StoredTrial t;
  while (reader.next(t)) visit(t);
}

void ResultStore::for_each_metrics(std::int32_t point, const std::vector<Metric>& metrics,
                                   const std::function<void(const TrialKey&, const double*)>& visit) const {
  std::string columns;
  for (const Metric m : metrics) columns += ", " + metrics_[m].name;
  Statement q(db_,
              fmt::format("SELECT strategy, trial{} FROM trials WHERE point = ? ORDER BY strategy, trial", columns));
  q.bind(1, std::int64_t{point});
  std::vector<double> values(metrics.size());
  while (q.step()) {
    for (std::size_t k = 0; k < metrics.size(); ++k) values[k] = q.real(2 + static_cast<int>(k));
    const TrialKey key{point, static_cast<std::int32_t>(q.integer(0)), q.integer(1)};
    check_cell(key);
    visit(key, values.data());
  }
}

std::vector<std::vector<double>> ResultStore::metric(std::int32_t point, Metric m, std::int64_t n) const {
  Statement q(db_, fmt::format("SELECT strategy, {} FROM trials WHERE point = ? AND trial < ? ORDER BY strategy, trial",
                               metrics_[m].name));
  q.bind(1, std::int64_t{point}).bind(2, n);
  std::vector<std::vector<double>> out;
  while (q.step()) {
    const auto s = static_cast<std::size_t>(q.integer(0));
    if (out.size() <= s) out.resize(s + 1);
    out[s].push_back(q.real(1));
  }
  return out;
}

const ErrorHistogram& ResultStore::histogram(std::int32_t point, std::int32_t strategy, bool tracking) const {
  const TrialHistograms& h = hist_.at({point, strategy});
  return tracking ? h.track : h.chord;
}

const RecoveryHistogram& ResultStore::recovery(std::int32_t point, std::int32_t strategy, int i,
                                               RecoveryEvent event) const {
  return hist_.at({point, strategy}).recovery(event, i);
}

}  // namespace poltrack
