#include "framework/engine/mpi/rank_zero.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "framework/core/stop_signal.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/mpi/transport.hpp"

namespace poltrack {
namespace {

using namespace std::chrono_literals;
using namespace mpi;

// The next chunk of the work list for a rank of `threads` threads: a third of what
// remains shared among the ranks, at least a trial a thread, at most 64.
class Dispenser {
 public:
  Dispenser(std::size_t size, int ranks) : size_(size), ranks_(static_cast<std::size_t>(ranks)) {}
  std::pair<std::size_t, std::size_t> take(int threads) {
    const std::lock_guard lock(m_);
    if (closed_ || next_ == size_) return {next_, next_};
    const std::size_t remaining = size_ - next_, t = static_cast<std::size_t>(std::max(threads, 1));
    const std::size_t n = std::min(remaining, std::clamp(remaining / (3 * ranks_), t, 64 * t));
    next_ += n;
    return {next_ - n, next_};
  }
  void close() {
    const std::lock_guard lock(m_);
    closed_ = true;
  }

 private:
  std::mutex m_;
  std::size_t size_, ranks_, next_ = 0;
  bool closed_ = false;
};

// One run() on rank 0. Two threads hand results to the sink, one at a time: this
// rank's own pipeline (its serial stage, as without MPI) and the thread that talks to
// the workers, which answers a worker's finished chunk with the next one before it
// stores the results.
class RankZeroRun {
 public:
  RankZeroRun(const MpiSession& session, const std::vector<TrialKey>& keys,
              const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink,
              int threads)
      : session_(session),
        keys_(keys),
        trace_(trace),
        sink_(sink),
        threads_(threads),
        work_(keys.size(), session.ranks()),
        dealt_(session.ranks() == 1) {}

  void run(const ExperimentConfig& cfg) {
    if (session_.ranks() > 1) talker_ = std::thread([this] { talk(); });
    try {
      run_trials(
          cfg, [this](TrialKey& k, const std::atomic<bool>&) { return next(k); }, threads_, trace_,
          [this](TrialResult&& r) { deliver(std::move(r)); });
      wait_for_workers();
    } catch (...) {
      finish();
      throw;
    }
    finish();
    if (talk_error_) std::rethrow_exception(talk_error_);
    throw_if_stopped(
        "rank 0 stopped the run (as mpirun or Slurm stop a job that is cancelled or whose rank failed); the "
        "trials committed so far stay in the store, and running the command again resumes");
  }

 private:
  bool running() const { return !stop_.load() && !stop_signal(); }

  // After its first failure the sink sees no more results.
  void deliver(TrialResult&& r) {
    const std::lock_guard lock(sink_m_);
    if (sink_failed_) return;
    try {
      sink_(std::move(r));
    } catch (...) {
      sink_failed_ = true;
      stop_ = true;
      throw;
    }
    ++delivered_;
  }
  bool all_delivered() {
    const std::lock_guard lock(sink_m_);
    return delivered_ == keys_.size();
  }

  // This rank's pipeline's input. It waits until the workers' first chunks are dealt:
  // they are then the same chunks however the threads are scheduled (rank 0 may
  // otherwise run nearly the whole work list of small trials before a loaded machine
  // runs the talking thread).
  bool next(TrialKey& k) {
    dealt_.wait(false);
    if (!running()) return false;
    if (at_ == end_) std::tie(at_, end_) = work_.take(threads_);
    if (at_ == end_) return false;
    k = keys_[at_++];
    return true;
  }

  void wait_for_workers() {
    for (auto pause = 50us; running() && !all_delivered(); pause = std::min<std::chrono::microseconds>(2 * pause, 2ms))
      std::this_thread::sleep_for(pause);
  }

  void finish() {
    work_.close();
    stop_ = true;
    if (talker_.joinable()) talker_.join();
  }

  void mark_dealt() {
    dealt_ = true;
    dealt_.notify_all();
  }

  // The talking thread: chunks out, results in, until every result is delivered.
  void talk() {
    PendingSends sends;  // chunks: started, never waited for, while results come in
    try {
      // Two chunks each: the second is there when the first is done.
      for (int round = 0; round < 2; ++round)
        for (int w = 1; w < session_.ranks(); ++w) send_chunk(sends, w);
      mark_dealt();
      while (running() && !all_delivered()) {
        sends.progress();
        Message msg;
        if (try_receive(MPI_ANY_SOURCE, msg)) {
          take(msg, sends);
        } else {
          // A worker's results do not wait on this (it sent them with MPI_Isend and goes
          // on), so a poll a millisecond is enough; 20 µs while a chunk goes out.
          std::this_thread::sleep_for(sends.empty() ? 1000us : 20us);
        }
      }
    } catch (...) {
      talk_error_ = std::current_exception();
      stop_ = true;
      mark_dealt();
    }
    // The workers' couriers take every message — unless the job is being stopped, when
    // they may be gone (the destructor keeps the buffers).
    if (!stop_signal()) sends.wait_all();
  }

  void send_chunk(PendingSends& sends, int w) {
    const auto [first, last] = work_.take(session_.peer(w).threads);
    TrialChunk c;
    for (std::size_t i = first; i < last; ++i) {
      c.keys.push_back(keys_[i]);
      c.traced.push_back(trace_(keys_[i]) ? 1 : 0);
    }
    sends.start(w, kWork, to_bytes(c));
  }

  void take(const Message& msg, PendingSends& sends) {
    if (msg.tag == kFailed)
      throw from_bytes<Failure>(msg.bytes).error(
          fmt::format("rank {} (host {})", msg.from, session_.peer(msg.from).host));
    if (msg.tag != kResults)
      throw Error(ErrorCategory::internal, fmt::format("rank {} sent message {} while trials ran", msg.from, msg.tag));
    ResultBatch r = from_bytes<ResultBatch>(msg.bytes);
    if (r.last) send_chunk(sends, msg.from);
    for (TrialResult& t : r.results) deliver(std::move(t));
  }

  const MpiSession& session_;
  const std::vector<TrialKey>& keys_;
  const std::function<bool(const TrialKey&)>& trace_;
  const std::function<void(TrialResult&&)>& sink_;
  const int threads_;
  Dispenser work_;
  std::mutex sink_m_;
  std::size_t delivered_ = 0;
  bool sink_failed_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> dealt_;
  std::exception_ptr talk_error_;
  std::thread talker_;
  std::size_t at_ = 0, end_ = 0;  // the chunk this rank's pipeline takes its keys from
};

}  // namespace

MpiExecutor::MpiExecutor(MpiSession& session, const ExperimentConfig& cfg, int threads)
    : session_(session), threads_(resolved_threads(threads)) {
  session_.greet(cfg);
}

ExecutorInfo MpiExecutor::describe() const {
  ExecutorInfo info{"mpi", session_.ranks(), {threads_}, {host_name()}};
  for (int w = 1; w < session_.ranks(); ++w) {
    info.threads.push_back(session_.peer(w).threads);
    info.hosts.push_back(session_.peer(w).host);
  }
  return info;
}

void MpiExecutor::run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
                      const std::function<bool(const TrialKey&)>& trace,
                      const std::function<void(TrialResult&&)>& sink) {
  if (keys.empty()) return;
  RankZeroRun(session_, keys, trace, sink, threads_).run(cfg);
}

}  // namespace poltrack
