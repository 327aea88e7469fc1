#include "framework/engine/mpi/worker.hpp"

#include <chrono>
#include <thread>

#include "framework/core/stop_signal.hpp"
#include "framework/engine/executor.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/mpi/transport.hpp"
#include "framework/engine/revision.hpp"

namespace poltrack::mpi {
namespace {

using namespace std::chrono_literals;

// Results go back in small messages: a traced trial's alone (its trace is large), and
// whenever a chunk is done, which asks rank 0 for the next.
constexpr std::size_t kBatch = 32;

}  // namespace

WorkerRank::WorkerRank(int threads) : threads_(resolved_threads(threads)) {}

Hello WorkerRank::hello(const std::function<ExperimentConfig()>& load, ExperimentConfig& cfg) const {
  Hello h;
  h.host = host_name();
  h.revision = git_revision();
  h.threads = threads_;
  try {
    cfg = load();
    h.identity = cfg.identity;
  } catch (const std::exception& e) {
    const Failure f = Failure::of(e);
    h.error = f.what;
    h.category = f.category;
  }
  return h;
}

int WorkerRank::run(const std::function<ExperimentConfig()>& load) {
  ExperimentConfig cfg;
  const Hello h = hello(load, cfg);
  send(0, kHello, to_bytes(h));
  if (h.error.empty()) {
    run_pipeline(cfg);
  } else {  // rank 0 stops at our hello; we wait for its stop
    while (receive(0).tag != kStop) {
    }
  }
  send(0, kBye, {});
  return 0;
}

void WorkerRank::run_pipeline(const ExperimentConfig& cfg) {
  std::thread talker([this] { courier(); });
  try {
    run_trials(
        cfg, [this](TrialKey& k, const std::atomic<bool>& failing) { return next(k, failing); }, threads_,
        [this](const TrialKey& k) { return traced(k); }, [this](TrialResult&& r) { sink(std::move(r)); });
    // A signal to this rank alone would leave rank 0 waiting for the chunks it dropped.
    throw_if_stopped("this rank's trials in flight were dropped");
  } catch (const std::exception& e) {
    post(kFailed, to_bytes(Failure::of(e)));  // rank 0 stops at a failure
  } catch (...) {
    post(kFailed, to_bytes(Failure{"an unknown failure"}));
  }
  {
    const std::lock_guard lock(m_);
    ended_ = true;
    mail_cv_.notify_one();
  }
  talker.join();
}

void WorkerRank::courier() {
  PendingSends sends;
  while (courier_round(sends)) {
  }
  sends.wait_all();
}

bool WorkerRank::courier_round(PendingSends& sends) {
  std::deque<std::pair<Tag, std::string>> mail;
  {
    const std::lock_guard lock(m_);
    mail.swap(outbox_);
    if (ended_ && stop_ && mail.empty()) return false;
  }
  bool got = false;
  try {
    for (auto& [tag, bytes] : mail) {
      if (tag == kFailed) broken_ = true;
      if (!broken_ || tag == kFailed) sends.start(0, tag, std::move(bytes));
    }
    sends.progress();
    Message msg;
    got = try_receive(0, msg);
    if (got) take(msg);
  } catch (const std::exception& e) {
    fail(sends, Failure::of(e));
  } catch (...) {
    fail(sends, Failure{"an unknown failure while talking to rank 0"});
  }
  if (got || !mail.empty()) return true;
  // Until the sink has mail: every 250 µs while a send is under way (rank 0 polls each
  // millisecond), else every millisecond — a worker holds a chunk in hand, so nothing is
  // urgent, and each wake-up takes a core from the trials (polling every 20 µs cost a
  // worker of one thread 5000 preemptions a second). An ended pipeline only waits for
  // rank 0's stop.
  std::unique_lock lock(m_);
  mail_cv_.wait_for(lock, sends.empty() ? 1000us : 250us, [this] { return !outbox_.empty() || (ended_ && stop_); });
  return true;
}

void WorkerRank::take(const Message& msg) {
  if (msg.tag == kStop) {
    const std::lock_guard lock(m_);
    stop_ = true;
    queued_.clear();  // what is still queued is not run: rank 0 stops
    keys_cv_.notify_all();
  } else if (msg.tag == kWork && !broken_) {
    take_chunk(msg.bytes);
  }
}

void WorkerRank::take_chunk(const std::string& bytes) {
  const TrialChunk c = from_bytes<TrialChunk>(bytes);
  const std::lock_guard lock(m_);
  if (!c.keys.empty()) remaining_[++chunks_] = c.keys.size();
  for (std::size_t i = 0; i < c.keys.size(); ++i) {
    queued_.push_back(c.keys[i]);
    chunk_of_[c.keys[i]] = chunks_;
    if (c.traced[i]) traced_.insert(c.keys[i]);
  }
  keys_cv_.notify_all();
}

void WorkerRank::fail(PendingSends& sends, const Failure& f) {
  try {
    if (!broken_) sends.start(0, kFailed, to_bytes(f));
  } catch (...) {  // nothing left to tell rank 0 with: mpirun's end of the job will
  }
  broken_ = true;
  const std::lock_guard lock(m_);
  queued_.clear();
  keys_cv_.notify_all();
}

bool WorkerRank::next(TrialKey& k, const std::atomic<bool>& failing) {
  std::unique_lock lock(m_);
  while (!failing.load()) {
    if (!queued_.empty()) {
      k = queued_.front();
      queued_.pop_front();
      return true;
    }
    if (stop_) return false;
    keys_cv_.wait_for(lock, 1ms);
  }
  return false;
}

bool WorkerRank::traced(const TrialKey& k) {
  const std::lock_guard lock(m_);
  return traced_.count(k) > 0;
}

void WorkerRank::sink(TrialResult&& r) {
  {
    const std::lock_guard lock(m_);
    const auto it = chunk_of_.find(r.key);
    out_.last = --remaining_[it->second] == 0;
    if (out_.last) remaining_.erase(it->second);
    chunk_of_.erase(it);
    traced_.erase(r.key);
  }
  const bool big = !r.trace.empty();
  out_.results.push_back(std::move(r));
  if (big || out_.last || out_.results.size() >= kBatch) {
    std::string bytes = to_bytes(out_);
    out_.results.clear();
    post(kResults, std::move(bytes));
  }
}

void WorkerRank::post(Tag tag, std::string bytes) {
  const std::lock_guard lock(m_);
  outbox_.emplace_back(tag, std::move(bytes));
  mail_cv_.notify_one();
}

}  // namespace poltrack::mpi
