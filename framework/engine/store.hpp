// The results store: one SQLite database, results.sqlite, in a run's folder.
//
// Tables (documented in docs/outputs.md, "Results store"):
//   experiment    one row: name, identity hash, normalized configuration, versions
//   sweep_points  point index, variant, axis values, clock
//   strategies    (point, strategy index): label, registry name, oracle flag, parameters
//   trials        (point, strategy, trial): oracle use, wall time, estimated device
//                 parameters, and one REAL column per metric (NULL = undefined); the
//                 master seed is the experiment's, so no row repeats it
//   histograms    (point, strategy, kind): merged chord-error and recovery-time counts
//   trial_properties (point, strategy, trial, name): the plugins' per-trial properties
// Finished trials are committed in small transactions, each with its histogram
// counts, so a killed run loses at most the last fraction of a second of work and
// resumes exactly. Integer histogram counts make merging order-independent.
//
// A store belongs to one configuration identity (config.hpp); opening it with
// another is refused unless replace is asked for. Not thread-safe: one owner.
#pragma once

#include <bitset>
#include <compare>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/core/error.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/store_integrity.hpp"
#include "framework/format/results_layout.hpp"
#include "framework/stats/histogram.hpp"
#include "framework/stats/recovery_histogram.hpp"

struct sqlite3;

namespace poltrack {

class Statement;

// A store that cannot be read or written is internal; one that belongs to another
// configuration or build is a failed precondition (the user chooses --force or --out).
struct StoreError : Error {
  explicit StoreError(const std::string& what, ErrorCategory c = ErrorCategory::internal) : Error(c, what) {}
};

// A stored trial: its key and numbers (no histograms, no trace).
struct StoredTrial {
  TrialKey key;
  TrialMetrics metrics;
  bool oracle_used = false;
  double seconds = 0.0;
  std::vector<StageParams> estimated;
  std::vector<std::pair<std::string, double>> properties;  // by column, as reported (NaN = undefined)
};

// What `poltrack repair` found and did.
struct RepairReport {
  IntegrityReport found;
  std::int64_t dropped = 0;  // trials deleted (the next run recomputes them)
};

// "shard 2/3", or "the whole work list".
std::string shard_text(const Shard& s);

// What a store says of itself, read without opening it for a run (poltrack merge).
struct StoreHeader {
  std::filesystem::path file;
  std::string experiment, identity, config_json, revision;
  std::string config_text, config_path;  // the configuration as its run read it
  Shard shard;
};
// Throws StoreError: no store there (bad_input); not a poltrack store, or one of
// another schema (failed_precondition).
StoreHeader read_store_header(const std::filesystem::path& dir);

// Checks the store in `dir` and drops what failed its checks (store_integrity.hpp).
// Page damage cannot be repaired: a failed_precondition error says to use --force.
RepairReport repair_results(const std::filesystem::path& dir);

// The trial keys a store holds, one bit each in pages of consecutive trial indices of
// one (point, strategy): a shard's trial t is its slot t / N, so a shard's bits are as
// dense as a whole run's (1/8 byte a trial where a std::set<TrialKey> took about 64),
// and a sparse set costs at most a page a key, never the span of its indices.
class TrialKeySet {
 public:
  explicit TrialKeySet(const Shard& shard = {}) : shard_(shard) {}
  bool contains(const TrialKey& k) const {
    if (k.trial < 0 || !shard_.holds(k)) return false;
    const auto it = pages_.find(page_of(k));
    return it != pages_.end() && it->second[bit_of(k)];
  }
  // False if the key is already held. A key of another shard, or a negative index, is
  // the caller's to refuse.
  bool insert(const TrialKey& k);
  std::size_t size() const { return size_; }

 private:
  static constexpr std::int64_t kPageBits = 4096;
  struct PageKey {
    std::int32_t point, strategy;
    std::int64_t page;
    auto operator<=>(const PageKey&) const = default;
  };
  std::int64_t slot(const TrialKey& k) const { return k.trial / shard_.stride(); }
  PageKey page_of(const TrialKey& k) const { return {k.point, k.strategy, slot(k) / kPageBits}; }
  std::size_t bit_of(const TrialKey& k) const { return static_cast<std::size_t>(slot(k) % kPageBits); }

  Shard shard_;
  std::map<PageKey, std::bitset<kPageBits>> pages_;
  std::size_t size_ = 0;
};

class ResultStore {
 public:
  // Opens or creates dir/results.sqlite for cfg. `replace` deletes the store of
  // whatever configuration first (the store only: ResultsFolder::clear_results
  // removes the traces and exports).
  // A shard's store holds that shard's trials only, and is refused to another shard.
  ResultStore(const std::filesystem::path& dir, const ExperimentConfig& cfg, bool replace, const Shard& shard = {});
  const Shard& shard() const { return shard_; }
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

  static std::filesystem::path file_in(const std::filesystem::path& dir) { return dir / layout::kStore; }
  // Deletes the store in `dir` (the file and its journals), if any.
  static void remove_files(const std::filesystem::path& dir);

  bool has(const TrialKey& k) const { return finished_.contains(k); }
  std::size_t size() const { return finished_.size(); }

  // Commits the trials in one transaction, with their histogram counts.
  void commit(const std::vector<TrialResult>& batch);
  // Adds every trial of `shard` (a store of the same configuration and build whose
  // trials this one does not hold) in one transaction: rows and properties copied as
  // stored, with their checksums, and the merged histograms summed. The caller checks
  // that the keys are disjoint (a shared key fails the transaction, leaving this as it was).
  void absorb(const ResultStore& shard);
  // Copies the committed trials from the write-ahead log into the database file on a
  // thread of its own (a second connection), while this one goes on reading: the copy
  // and its sync, which closing the store makes otherwise, overlap the exports.
  void checkpoint_in_background();
  // Waits for that copy (the destructor does too).
  void wait_for_checkpoint() {
    if (checkpoint_.joinable()) checkpoint_.join();
  }

  // The stored trials of one point, ordered by (strategy, trial), one at a time: the
  // reader holds one row whatever the trial count. Reads through the store's
  // connection: one thread at a time, and not across a commit.
  class TrialReader {
   public:
    TrialReader(const ResultStore& store, std::int32_t point);
    ~TrialReader();
    TrialReader(const TrialReader&) = delete;
    TrialReader& operator=(const TrialReader&) = delete;
    bool next(StoredTrial& t);  // false after the last

   private:
    const ResultStore& store_;
    std::filesystem::path file_;
    std::int32_t point_;
    std::unique_ptr<Statement> trials_, properties_;
    bool property_ = false;  // properties_ holds a row not yet taken
  };
  // Each of them through a TrialReader.
  void for_each_trial(std::int32_t point, const std::function<void(const StoredTrial&)>& visit) const;
  // The values of `metrics` of each stored trial of one point, ordered by (strategy,
  // trial): visit(key, values), values[k] the k-th metric's (NaN = undefined).
  void for_each_metrics(std::int32_t point, const std::vector<Metric>& metrics,
                        const std::function<void(const TrialKey&, const double*)>& visit) const;
  // Values of one metric at a point: [strategy][i] for trials 0..n-1 that are stored.
  std::vector<std::vector<double>> metric(std::int32_t point, Metric m, std::int64_t n) const;

  const ErrorHistogram& histogram(std::int32_t point, std::int32_t strategy, bool tracking) const;
  // Merged recovery times to the first (i = 0) or second (1) recovery threshold,
  // after target changes or after transients.
  const RecoveryHistogram& recovery(std::int32_t point, std::int32_t strategy, int i,
                                    RecoveryEvent event = RecoveryEvent::target_change) const;

 private:
  void exec(const char* sql);
  // Opening, in named steps; each check throws StoreError with refusal()'s message.
  void open_connection();
  bool holds_experiment() const;
  void reopen(const std::filesystem::path& dir, const ExperimentConfig& cfg);
  void check_integrity(const std::filesystem::path& dir) const;
  void follow_latest_run(const ExperimentConfig& cfg);
  void load_finished();
  void load_histograms(const ExperimentConfig& cfg);
  // A row of a (point, strategy) the configuration does not have is corrupt.
  void check_cell(const TrialKey& k) const;
  static void checkpoint(const std::filesystem::path& file);
  void create(const ExperimentConfig& cfg);
  // Sets the header's checksum to what the header now holds.
  void seal_header();
  void refuse_foreign_database();
  // The row's checksum and histogram check; `estimated` is the row's estimated_json.
  std::pair<std::uint64_t, std::uint64_t> checksums(const TrialResult& r, const std::string& estimated) const;

  sqlite3* db_ = nullptr;
  std::filesystem::path file_;
  Shard shard_;
  std::thread checkpoint_;
  MetricTable metrics_;   // the experiment's metric names (its recovery thresholds)
  HistogramKinds kinds_;  // the histograms' kinds, for the experiment's thresholds
  TrialKeySet finished_;
  // The merged histograms of each (point, strategy).
  using Cell = std::pair<std::int32_t, std::int32_t>;
  std::map<Cell, TrialHistograms> hist_;
  // Writes one cell's merged histograms, a row per kind, through `insert` (INSERT OR REPLACE).
  void write_cell(Statement& insert, const Cell& cell, const TrialHistograms& h) const;
};

}  // namespace poltrack
