// A finished trial's result as bytes, for shipping between MPI ranks: cereal's binary
// archive over every field of TrialResult (metrics, properties, estimates,
// histograms, trace), exact to the bit — doubles are copied, not formatted — so rank 0
// stores what the rank that ran the trial computed. Ranks are the same build on one
// architecture (the manifest's revision, checked at start), so byte order is native.
#pragma once

#include <cereal/archives/binary.hpp>
#include <cereal/types/array.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/utility.hpp>
#include <cereal/types/vector.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "framework/engine/runner.hpp"

namespace poltrack {

template <class Archive>
void serialize(Archive& ar, TrialKey& k) {
  ar(k.point, k.strategy, k.trial);
}
template <class Archive>
void serialize(Archive& ar, StageParams& p) {
  ar(p.v_pi, p.v0, p.va_bias, p.vc_bias);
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
  ar(r.key, r.metrics.values, r.oracle_used, r.estimated, sparse(r.chord_hist.counts()), sparse(r.track_hist.counts()));
  for (RecoveryHistogram& h : r.recover) ar(sparse(h.counts()));
  ar(r.trace, r.properties, r.seconds);
}

// The MPI executor's messages (app/mpi_executor.hpp). Rank 0 to a worker: keys to
// run, and whether to keep each one's trace.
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

// Trial keys and results as one message's bytes, and back.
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

}  // namespace poltrack
