#include "framework/engine/merge.hpp"

#include "framework/core/stop_signal.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>

#include "framework/engine/atomic_file.hpp"
#include "framework/engine/results_folder.hpp"
#include "framework/engine/revision.hpp"
#include "framework/engine/traces.hpp"

namespace poltrack {
namespace fs = std::filesystem;

namespace {

Error refused(const std::string& what) { return Error(ErrorCategory::failed_precondition, what); }

std::string describe(const ShardStore& s) {
  return fmt::format("{} (experiment '{}', identity {})", s.dir.string(), s.header.experiment, s.header.identity);
}

// "shard 3/4 is missing", "shards 2/4 and 4/4 are missing", "12 of the 20 shards are
// missing (2/20, 3/20, ... and 2 more)": the first ten by index.
std::string missing_text(const std::vector<std::int64_t>& first, std::int64_t absent, std::int64_t n) {
  std::string list;
  for (std::size_t i = 0; i < first.size(); ++i)
    list += fmt::format(
        "{}{}/{}", i == 0 ? "" : (i + 1 == first.size() && absent == 1 + static_cast<std::int64_t>(i) ? " and " : ", "),
        first[i], n);
  if (absent == 1) return fmt::format("shard {} is missing", list);
  if (absent <= static_cast<std::int64_t>(first.size())) return fmt::format("shards {} are missing", list);
  return fmt::format("{} of the {} shards are missing ({} and {} more)", absent, n, list,
                     absent - static_cast<std::int64_t>(first.size()));
}

void check_like_first(const ShardStore& first, const ShardStore& s) {
  if (s.header.shard.whole())
    throw refused(
        fmt::format("{} holds a whole run, not a shard: merge combines the folders of `poltrack run "
                    "--shard I/N`",
                    s.dir.string()));
  if (s.header.shard.index < 1 || s.header.shard.index > s.header.shard.count)
    throw StoreError(fmt::format("{}: the store is corrupt (shard {}/{})", s.header.file.string(), s.header.shard.index,
                                 s.header.shard.count));
  if (s.header.revision != git_revision())
    throw refused(
        fmt::format("{} was written by another poltrack build (revision {}; this is {}); merge shards "
                    "with the build that ran them",
                    s.dir.string(), s.header.revision, git_revision()));
  if (s.header.identity != first.header.identity)
    throw refused(fmt::format("{} holds a shard of another configuration than {}", describe(s), describe(first)));
  if (s.header.config_json != first.header.config_json)
    throw refused(
        fmt::format("{} and {} hold shards of one configuration run with other settings (trials, traces, "
                    "baseline or figures)",
                    s.dir.string(), first.dir.string()));
  if (s.header.shard.count != first.header.shard.count)
    throw refused(fmt::format("{} holds {} and {} holds {}: shards of different splits do not merge", s.dir.string(),
                              shard_text(s.header.shard), first.dir.string(), shard_text(first.header.shard)));
}

// The trials and traces a shard must hold; refused unless it holds them and no more.
void check_complete(const ExperimentConfig& cfg, const ShardStore& s, const ResultStore& store) {
  const Shard& shard = s.header.shard;
  std::int64_t want = 0, have = 0, traces_missing = 0;
  for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg.points.size()); ++p)
    for_each_trial(cfg, p, 0, cfg.trials, shard, [&](const TrialKey& k) {
      ++want;
      if (store.has(k)) ++have;
      if (traced(cfg, k) && !fs::exists(s.dir / trace_path(cfg, k))) ++traces_missing;
    });
  if (have < want || traces_missing > 0)
    throw refused(
        fmt::format("{} holds an unfinished {}: {} of its {} trials{}; finish it with `poltrack run {} "
                    "--trials {} --seed {} --shard {}/{} --out {}` (it resumes), then merge again",
                    s.dir.string(), shard_text(shard), have, want,
                    traces_missing ? fmt::format(", {} trace(s) missing", traces_missing) : "", cfg.file, cfg.trials,
                    cfg.seed, shard.index, shard.count, s.dir.string()));
  if (static_cast<std::int64_t>(store.size()) != want)
    throw StoreError(fmt::format("{}: the store is corrupt (it holds {} trials where {} has {})",
                                 ResultStore::file_in(s.dir).string(), store.size(), shard_text(shard), want));
}

void copy_traces(const ExperimentConfig& cfg, const ShardStore& s, const fs::path& out,
                 std::vector<fs::path>& written) {
  for (const std::int64_t t : cfg.traces) {
    if (t >= cfg.trials) continue;
    for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg.points.size()); ++p)
      for_each_trial(cfg, p, t, t + 1, s.header.shard, [&](const TrialKey& k) {
        std::ifstream in(s.dir / trace_path(cfg, k), std::ios::binary);
        AtomicFile file(out / trace_path(cfg, k));
        file.out() << in.rdbuf();
        if (!in) throw StoreError(fmt::format("{}: cannot be read", (s.dir / trace_path(cfg, k)).string()));
        file.commit();
        written.push_back(out / trace_path(cfg, k));
      });
  }
}

}  // namespace

std::vector<ShardStore> check_shard_set(const std::vector<fs::path>& dirs) {
  std::vector<ShardStore> shards;
  for (const fs::path& d : dirs) shards.push_back({d, read_store_header(d)});
  if (shards.empty()) throw Error(ErrorCategory::bad_input, "merge: give the shards' results folders");
  for (const ShardStore& s : shards) check_like_first(shards.front(), s);
  const std::int64_t n = shards.front().header.shard.count;
  std::map<std::int64_t, const ShardStore*> by_index;
  for (const ShardStore& s : shards) {
    const auto [it, fresh] = by_index.emplace(s.header.shard.index, &s);
    if (!fresh) {
      std::error_code ec;
      throw refused(fs::equivalent(it->second->dir, s.dir, ec)
                        ? fmt::format("{} is given twice", s.dir.string())
                        : fmt::format("{} and {} both hold {}: they overlap", it->second->dir.string(), s.dir.string(),
                                      shard_text(s.header.shard)));
    }
  }
  std::vector<std::int64_t> missing;  // the first ten
  for (std::int64_t i = 1; i <= n && missing.size() < 10; ++i)
    if (!by_index.count(i)) missing.push_back(i);
  if (const auto absent = n - static_cast<std::int64_t>(by_index.size()); absent > 0)
    throw refused(fmt::format("{}: merge needs all {} shards of the run (given {})", missing_text(missing, absent, n),
                              n, by_index.size()));
  std::vector<ShardStore> ordered;
  for (const auto& [i, s] : by_index) ordered.push_back(*s);
  return ordered;
}

void check_shards(const ExperimentConfig& cfg, const std::vector<ShardStore>& shards) {
  for (const ShardStore& s : shards) {
    const ResultsFolder folder(s.dir);  // no run writes the shard while it is read
    const ResultStore store(s.dir, cfg, false, s.header.shard);
    check_complete(cfg, s, store);
  }
}

std::int64_t merge_shards(const ExperimentConfig& cfg, const std::vector<ShardStore>& shards, ResultStore& merged,
                          const fs::path& out, std::vector<fs::path>& written) {
  std::int64_t trials = 0;
  for (const ShardStore& s : shards) {
    throw_if_stopped(fmt::format("{}: the merge is undone, nothing of it is kept", out.string()));
    const ResultsFolder folder(s.dir);
    const ResultStore store(s.dir, cfg, false, s.header.shard);
    check_complete(cfg, s, store);  // again: it was unlocked since check_shards
    merged.absorb(store);
    copy_traces(cfg, s, out, written);
    trials += static_cast<std::int64_t>(store.size());
  }
  return trials;
}

}  // namespace poltrack
