// The messages ranks exchange in an MPI run (session.hpp) and their bytes: cereal's
// binary archive over every field of TrialResult (metrics, properties, estimates,
// histograms, trace), exact to the bit — doubles are copied, not formatted — so rank 0
// stores what the rank that ran the trial computed. Ranks are the same build on one
// architecture (the manifest's revision, checked at start), so byte order is native.
// Header-only and free of MPI: the benchmarks read messages without an MPI build.
#pragma once

#include <cereal/archives/binary.hpp>
#include <cereal/types/array.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/utility.hpp>
#include <cereal/types/vector.hpp>

#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "framework/core/error.hpp"
#include "framework/engine/runner.hpp"

namespace poltrack {

template <class Archive>
void serialize(Archive& ar, TrialKey& k) {
  ar(k.point, k.strategy, k.trial);
}
template <class Archive>
void serialize(Archive& ar, StageParams& p) {
  visit_fields(p, [&](const auto&, double& v) { ar(v); });
}
template <class Archive>
void serialize(Archive& ar, Voltages& v) {
  ar(v.v, v.count);
}
template <class Archive>
void serialize(Archive& ar, TraceRow& r) {
  auto vec = [&](Stokes& s) { ar(s.x(), s.y(), s.z()); };
  ar(r.period);
  vec(r.s_in);
  vec(r.s_out);
  vec(r.meas);
  vec(r.target);
  ar(r.applied, r.chord, r.hold_chord, r.hold_chord_max, r.phase);
}
// A histogram's counts as its nonzero bins, (bin, count): a trial fills a few dozen of
// the chord histogram's 1000-odd bins, so this ships about 1 kB a trial instead of 21.
template <std::size_t N>
struct SparseCounts {
  std::array<std::int64_t, N>* counts;
  template <class Archive>
  void save(Archive& ar) const {
    std::vector<std::pair<std::uint32_t, std::int64_t>> nonzero;
    for (std::size_t i = 0; i < N; ++i)
      if ((*counts)[i] != 0) nonzero.emplace_back(static_cast<std::uint32_t>(i), (*counts)[i]);
    ar(nonzero);
  }
  template <class Archive>
  void load(Archive& ar) {
    std::vector<std::pair<std::uint32_t, std::int64_t>> nonzero;
    ar(nonzero);
    counts->fill(0);
    for (const auto& [bin, count] : nonzero) {
      if (bin >= N) throw cereal::Exception("a histogram bin beyond the histogram");
      (*counts)[bin] = count;
    }
  }
};
template <std::size_t N>
SparseCounts<N> sparse(std::array<std::int64_t, N>& counts) {
  return {&counts};
}

template <class Archive>
void serialize(Archive& ar, TrialResult& r) {
  TrialResult::visit(r, [&](const char*, auto& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, TrialHistograms>)
      field.visit([&](std::size_t, auto& h) { ar(sparse(h.counts())); });
    else
      ar(field);
  });
}

namespace mpi {

// A message's kind, its MPI tag. Rank 0 hears kHello, kResults, kFailed, kBye; a worker
// hears kWork and kStop.
enum Tag : int { kHello = 1, kWork, kResults, kFailed, kStop, kBye };

// What a worker says once it has read the configuration.
struct Hello {
  std::string error;  // why it cannot run ("" if it can)
  int category = 0;   // the error's ErrorCategory
  std::string identity, revision, host;
  int threads = 1;
  template <class A>
  void serialize(A& ar) {
    ar(revision, error, category, identity, host, threads);  // the revision first: any build reads it
  }
};

// A failure on a worker (its trials, or its talk with rank 0): message and category.
struct Failure {
  std::string what;
  int category = static_cast<int>(ErrorCategory::internal);
  template <class A>
  void serialize(A& ar) {
    ar(what, category);
  }
  static Failure of(const std::exception& e) {
    const auto* own = dynamic_cast<const Error*>(&e);
    return {e.what(), static_cast<int>(own ? own->category() : ErrorCategory::internal)};
  }
  // The failure as rank 0 reports it, `where` (the rank and host) in front.
  Error error(const std::string& where) const {
    const ErrorCategory c = category == static_cast<int>(ErrorCategory::bad_input) ? ErrorCategory::bad_input
                            : category == static_cast<int>(ErrorCategory::failed_precondition)
                                ? ErrorCategory::failed_precondition
                                : ErrorCategory::internal;
    return Error(c, where + ": " + what);
  }
};

// Rank 0 to a worker: keys to run, and whether to keep each one's trace.
struct TrialChunk {
  std::vector<TrialKey> keys;
  std::vector<std::uint8_t> traced;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(keys, traced);
  }
};
// A worker to rank 0: finished trials; `last`: a chunk is done, send another.
struct ResultBatch {
  bool last = false;
  std::vector<TrialResult> results;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(last, results);
  }
};

// A message's bytes, and back.
template <class T>
std::string to_bytes(const T& value) {
  std::ostringstream out(std::ios::binary);
  {
    cereal::BinaryOutputArchive ar(out);
    ar(value);
  }
  return std::move(out).str();
}
template <class T>
T from_bytes(const std::string& bytes) {
  std::istringstream in(bytes, std::ios::binary);
  T value;
  cereal::BinaryInputArchive ar(in);
  ar(value);
  return value;
}

}  // namespace mpi
}  // namespace poltrack
