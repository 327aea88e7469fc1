// `replay`: measured SOPs from a file (plants/sop_series.hpp: a plain t,s1,s2,s3 CSV
// or a Thorlabs PAX1000 long-term export) played back at the control instants
// (plants/sop_playback.hpp), as the drift's input SOP or as the target schedule
// (docs/design.md §9). The file is read once, when the configuration is loaded, for
// all its sweep points and trials; its path is resolved from the configuration file's
// folder; its content's hash joins the plugin's normalized parameters, so a changed
// file is a new configuration and never reuses stored trials of the old one.
#include <fmt/format.h>
#include <sys/stat.h>

#include <compare>
#include <filesystem>
#include <map>
#include <mutex>

#include "framework/config/registry.hpp"
#include "framework/core/fnv1a.hpp"
#include "plants/sop_playback.hpp"
#include "plants/sop_speed.hpp"

namespace poltrack {
namespace {

struct ReplayOptions {
  std::string file;
  double time_scale = 1.0;
  double offset = 0.0;
  bool loop = false;
  std::string start = "fixed";
};

Schema<ReplayOptions> replay_schema() {
  Schema<ReplayOptions> s;
  s.text("file", &ReplayOptions::file,
         "the SOP series: CSV rows t,s1,s2,s3 (t in s) or a PAX1000 export; relative to the config's folder")
      .require("file")
      .number("time_scale", &ReplayOptions::time_scale, "s/s",
              "file seconds per simulated second (1000: a measurement played 1000 times faster)", between(1e-12, 1e12))
      .number("offset", &ReplayOptions::offset, "s", "file time, from its first sample, at the trial's start",
              between(0, 1e12))
      .flag("loop", &ReplayOptions::loop, "past the last sample, back to the first (else the last is held)")
      .choice(
          "start", &ReplayOptions::start, {"fixed", "random"},
          "fixed: every trial from `offset`; random: plus a uniform offset per trial that keeps it inside the file");
  return s;
}

// The path as the configuration means it: relative to the configuration file's folder.
std::filesystem::path resolve(const std::string& file, const Where& w) {
  const std::filesystem::path p(file);
  if (p.is_absolute() || w.file.empty()) return p;
  return std::filesystem::path(w.file).parent_path() / p;
}

std::uint64_t series_hash(const SopSeries& s) {
  std::uint64_t h = fnv1a(s.format);
  for (std::size_t i = 0; i < s.t.size(); ++i)
    h = fnv1a(fmt::format("{:a},{:a},{:a},{:a};", s.t[i], s.s[i].x(), s.s[i].y(), s.s[i].z()), h);
  return h;
}

// A file's series as read once, with its content hash.
struct LoadedSeries {
  std::shared_ptr<const SopTrack> track;
  std::string hash;  // hex
};

// The file as it is on disk now: a changed file (other size, time or inode) is read again.
struct FileStamp {
  std::string path;
  dev_t dev = 0;
  ino_t ino = 0;
  off_t size = 0;
  std::int64_t mtime_ns = 0;
  auto operator<=>(const FileStamp&) const = default;
};

// Every sweep point (and every trial) that replays one file shares one reading of it
// while any configuration holds it: a file read per point took 1.2 GB for 250 points.
std::shared_ptr<const LoadedSeries> load_shared(const std::filesystem::path& file) {
  auto load = [&] {
    SopSeries series = read_sop_series(file);
    auto out = std::make_shared<LoadedSeries>();
    out->hash = fmt::format("{:016x}", series_hash(series));
    out->track = std::make_shared<const SopTrack>(std::move(series));
    return std::shared_ptr<const LoadedSeries>(std::move(out));
  };
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return load();  // its reader names what is wrong
  const FileStamp stamp{file.string(), st.st_dev, st.st_ino, st.st_size,
                        std::int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec};
  static std::mutex mutex;
  static std::map<FileStamp, std::weak_ptr<const LoadedSeries>> cache;
  const std::lock_guard lock(mutex);
  std::erase_if(cache, [](const auto& e) { return e.second.expired(); });
  if (auto held = cache[stamp].lock()) return held;
  auto loaded = load();
  cache[stamp] = loaded;
  return loaded;
}

// Builds a replay plugin of either role: `make(track, options, context)` makes the product.
template <class Product, class Maker>
Plugin<Product> replay_plugin(std::string doc, Maker make) {
  Plugin<Product> p;
  p.name = "replay";
  p.doc = std::move(doc);
  const Schema<ReplayOptions> schema = replay_schema();
  p.params = schema.describe();
  p.build = [schema, make](const Entries& e, const Where& w, const Mark& at) {
    ReplayOptions opt{};
    schema.apply(e, w, at, opt, "'replay'");
    std::shared_ptr<const LoadedSeries> loaded;
    try {
      loaded = load_shared(resolve(opt.file, w));
    } catch (const Error& err) {  // unreadable or malformed: bad input, located in the config too
      if (err.category() != ErrorCategory::bad_input) throw;
      w.child("file").fail(at, err.what());
    }
    Built<Product> b;
    b.params = schema.to_tree(opt);
    b.params.add("content_hash", Tree::text(loaded->hash));
    // The reading itself is held (not only its track), so the next point finds it.
    b.make = [opt, loaded, make](const TrialContext& ctx) -> std::unique_ptr<Product> {
      return make(loaded->track, opt, ctx);
    };
    return b;
  };
  return p;
}

PlaybackOptions playback(const ReplayOptions& o) { return {o.time_scale, o.offset, o.loop}; }

// The per-trial random offset: uniform over one round (loop), else over what keeps
// the whole trial inside the file — or, when the trial is longer than what is left,
// no offset (the rest is held, and counted).
double random_offset(const ReplayOptions& o, const SopTrack& track, const TrialContext& ctx) {
  if (o.start != "random") return 0.0;
  RandomStream rng = ctx.rng;
  const SopSeries& s = track.series();
  const double trial = o.time_scale * static_cast<double>(ctx.clock.periods) * ctx.clock.period_s;
  const double room = o.loop ? track.duration() : std::max(0.0, s.t.back() - s.t.front() - o.offset - trial);
  return rng.uniform() * room;
}

class ReplayDrift final : public Drift {
 public:
  ReplayDrift(std::shared_ptr<const SopTrack> track, const ReplayOptions& o, const TrialContext& ctx)
      : playback_(track, playback(o), random_offset(o, *track, ctx)),
        period_s_(ctx.clock.period_s),
        speed_(ctx.clock.period_s) {
    s_ = playback_.at(0.0);
  }
  Stokes advance(std::int64_t period) override {
    const Stokes next = playback_.at(static_cast<double>(period) * period_s_);
    speed_.add(s_, next);
    s_ = next;
    return s_;
  }
  void report(TrialProperties& out) const override {
    speed_.report(out);
    out.set("held_periods", static_cast<double>(playback_.held()));
  }

 private:
  SopPlayback playback_;
  double period_s_;
  SopSpeed speed_;
  Stokes s_;
};

class ReplayTargets final : public TargetSchedule {
 public:
  ReplayTargets(std::shared_ptr<const SopTrack> track, const ReplayOptions& o, const TrialContext& ctx)
      : playback_(track, playback(o), random_offset(o, *track, ctx)), period_s_(ctx.clock.period_s) {}
  Stokes advance(std::int64_t period) override { return playback_.at(static_cast<double>(period) * period_s_); }

 private:
  SopPlayback playback_;
  double period_s_;
};

}  // namespace

void register_replay(Registry& r) {
  Plugin<Drift> d =
      replay_plugin<Drift>("measured SOPs from a file (CSV t,s1,s2,s3 or PAX1000 export), slerp between samples",
                           [](std::shared_ptr<const SopTrack> t, const ReplayOptions& o, const TrialContext& ctx) {
                             return std::make_unique<ReplayDrift>(std::move(t), o, ctx);
                           });
  d.properties = SopSpeed::properties();
  d.properties.push_back({"held_periods", "periods", "periods past the file's last sample, which held it (no loop)"});
  r.drifts.add(std::move(d));
  r.targets.add(replay_plugin<TargetSchedule>(
      "targets from a file of SOPs (CSV t,s1,s2,s3 or PAX1000 export), slerp between samples",
      [](std::shared_ptr<const SopTrack> t, const ReplayOptions& o, const TrialContext& ctx) {
        return std::make_unique<ReplayTargets>(std::move(t), o, ctx);
      }));
}

}  // namespace poltrack
