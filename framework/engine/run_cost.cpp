#include "framework/engine/run_cost.hpp"

#include <fmt/format.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>

#include "framework/core/utf8.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/store.hpp"
#include "framework/loop/recorder.hpp"

namespace poltrack {
namespace fs = std::filesystem;

namespace {

constexpr double kMiB = 1024.0 * 1024.0;
constexpr double kTraceCsvBytesPerRow = 300.0;  // measured: ~292 B for one stage
constexpr double kIndexBytesPerTrial = 24.0;    // work list key (16 bytes), the store's bit, slack
constexpr double kCellBytes = 4.0 * 8.0 * ErrorHistogram::kBins + 1024.0;

double store_row_bytes(const ExperimentConfig& cfg, std::size_t point, std::size_t strategy) {
  const SweepPoint& p = cfg.points[point];
  const double stages = static_cast<double>(p.scenario.device.stages.size());
  const double props = static_cast<double>(
      property_columns(cfg, static_cast<std::int32_t>(point), static_cast<std::int32_t>(strategy)).size());
  return 1.5 * (8.0 * (kMetricCount + 8) + 80.0 * stages + 60.0 * props);
}

double physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 8.0 * 1024 * kMiB;
}

// The folder itself, or its nearest existing parent: where it is or would be created.
fs::path existing_folder(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  while (!p.empty() && !fs::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  return p;
}

double free_space(const fs::path& p) {
  struct statvfs st {};
  if (::statvfs(p.c_str(), &st) != 0) return 1e300;  // unknown: no limit from it
  return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
}

std::string size_text(double bytes) {
  if (bytes >= 1024.0 * 1024 * kMiB) return fmt::format("{:.3g} TiB", bytes / (1024.0 * 1024 * kMiB));
  if (bytes >= 1024.0 * kMiB) return fmt::format("{:.3g} GiB", bytes / (1024.0 * kMiB));
  return fmt::format("{:.3g} MiB", bytes / kMiB);
}

}  // namespace

RunCost estimate_cost(const ExperimentConfig& cfg, int threads, const Shard& shard) {
  RunCost c;
  const auto all = cfg.stop.enabled ? std::max(cfg.stop.max_trials, cfg.trials) : cfg.trials;
  // The shard's trials of a cell: the indices below `all` that are I - 1 modulo N.
  const double per_cell =
      static_cast<double>(shard.whole() ? all : (all - (shard.index - 1) + shard.count - 1) / shard.count);
  double traced_per_cell = 0;
  for (std::int64_t k : cfg.traces) traced_per_cell += k < all && shard.holds(TrialKey{0, 0, k}) ? 1.0 : 0.0;
  double longest_trace = 0, cells = 0;
  for (std::size_t p = 0; p < cfg.points.size(); ++p) {
    const double periods = static_cast<double>(cfg.points[p].clock.periods);
    for (std::size_t s = 0; s < cfg.points[p].strategies.size(); ++s) {
      cells += 1;
      c.trials += per_cell;
      c.periods += per_cell * periods;
      c.traced_trials += traced_per_cell;
      c.disk += per_cell * store_row_bytes(cfg, p, s) + traced_per_cell * periods * kTraceCsvBytesPerRow;
      if (traced_per_cell > 0) longest_trace = std::max(longest_trace, periods);
    }
  }
  // The traces of the trials in flight, and of one waiting at the sink.
  const double in_flight = std::min(c.traced_trials, static_cast<double>(trials_in_flight(std::max(1, threads))) + 1.0);
  c.memory = c.trials * kIndexBytesPerTrial + cells * kCellBytes +
             in_flight * longest_trace * static_cast<double>(sizeof(TraceRow));
  return c;
}

ByteLimits byte_limits(const RunLimits& limits, const fs::path& dir) {
  ByteLimits b;
  b.memory_default = limits.memory <= 0;
  b.disk_default = limits.disk <= 0;
  b.memory = b.memory_default ? 0.5 * physical_memory() : limits.memory * kMiB;
  b.dir = dir;
  b.volume = existing_folder(dir);
  const double free = free_space(b.volume);
  b.disk = b.disk_default ? free : std::min(limits.disk * kMiB, free);
  b.disk_default = b.disk_default || b.disk == free;
  return b;
}

void check_cost(const ExperimentConfig& cfg, const RunCost& cost, const ByteLimits& limits) {
  const std::string what = fmt::format("trials {:.3g}, loop periods {:.3g}, traced trials {:.3g}", cost.trials,
                                       cost.periods, cost.traced_trials);
  if (cost.memory > limits.memory)
    throw Error(ErrorCategory::failed_precondition,
                fmt::format("{}: the run would need about {} of memory ({}), over the limit of {}{}; run fewer "
                            "trials, shorter traces or fewer sweep points, or raise limits.memory (MiB)",
                            cfg.file, size_text(cost.memory), what, size_text(limits.memory),
                            limits.memory_default ? " (half the machine's memory)" : ""));
  if (cost.disk > limits.disk)
    throw Error(
        ErrorCategory::failed_precondition,
        fmt::format("{}: the run would write about {} into {} (store and traces; {}), over the limit of "
                    "{}{}; run fewer trials or traces, or raise limits.disk (MiB)",
                    cfg.file, size_text(cost.disk), printable_utf8(limits.dir.string()), what, size_text(limits.disk),
                    limits.disk_default ? fmt::format(" (the free space of the file system of {})",
                                                      printable_utf8(limits.volume.string()))
                                        : ""));
}

}  // namespace poltrack
