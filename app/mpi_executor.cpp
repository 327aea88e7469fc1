#include "mpi_executor.hpp"

#include <mpi.h>
#include <oneapi/tbb/info.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <list>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "framework/core/stop_signal.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/revision.hpp"
#include "trial_archive.hpp"

namespace poltrack {
namespace {

using namespace std::chrono_literals;

enum Tag : int { kHello = 1, kWork, kResults, kFailed, kStop, kBye };

std::string host_name() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

int default_threads(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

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
// A trial that failed on a worker: its message and category.
struct Failure {
  std::string what;
  int category = 0;
  template <class A>
  void serialize(A& ar) {
    ar(what, category);
  }
};
Error error_of(int category, const std::string& what) {
  return Error(category == static_cast<int>(ErrorCategory::bad_input)             ? ErrorCategory::bad_input
               : category == static_cast<int>(ErrorCategory::failed_precondition) ? ErrorCategory::failed_precondition
                                                                                  : ErrorCategory::internal,
               what);
}

Failure failure_of(const std::exception& e) {
  const auto* own = dynamic_cast<const Error*>(&e);
  return {e.what(), static_cast<int>(own ? own->category() : ErrorCategory::internal)};
}

// The message's length as MPI counts it; beyond an int, a clear error.
int message_size(const std::string& bytes, int to) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX))
    throw Error(ErrorCategory::internal,
                fmt::format("a message of {} bytes to rank {} is beyond what MPI sends at once; trace fewer trials",
                            bytes.size(), to));
  return static_cast<int>(bytes.size());
}

void send(int to, Tag tag, const std::string& bytes) {
  MPI_Send(bytes.data(), message_size(bytes, to), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

struct Message {
  int from = -1, tag = 0;
  std::string bytes;
};

// Takes a waiting message from `from` (or MPI_ANY_SOURCE), if there is one.
bool try_receive(int from, Message& m) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  m.bytes.resize(static_cast<std::size_t>(n));
  m.from = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  MPI_Recv(m.bytes.data(), n, MPI_BYTE, m.from, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return true;
}

// Sends that a worker started and goes on from (MPI_Isend): its threads keep computing
// while rank 0 takes the bytes, and a worker that waits sleeps instead of spinning in
// MPI_Send, leaving its core to rank 0's threads.
class PendingSends {
 public:
  void start(int to, Tag tag, std::string bytes) {
    const int size = message_size(bytes, to);
    sends_.push_back({std::move(bytes), MPI_REQUEST_NULL});
    Send& s = sends_.back();
    MPI_Isend(s.bytes.data(), size, MPI_BYTE, to, tag, MPI_COMM_WORLD, &s.request);
  }
  // Moves the sends on; drops the finished ones.
  void progress() {
    for (auto it = sends_.begin(); it != sends_.end();) {
      int done = 0;
      MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
      it = done ? sends_.erase(it) : std::next(it);
    }
  }
  bool empty() const { return sends_.empty(); }
  // A send that never completes (its receiver died) keeps its buffer: the process ends
  // without MPI_Finalize then, and MPI may still read it.
  ~PendingSends() {
    if (!sends_.empty()) new std::list<Send>(std::move(sends_));  // NOLINT: kept on purpose
  }
  void wait_all() {
    for (auto pause = std::chrono::microseconds(10); progress(), !sends_.empty();) {
      std::this_thread::sleep_for(pause);
      pause = std::min<std::chrono::microseconds>(2 * pause, 1ms);
    }
  }

 private:
  struct Send {
    std::string bytes;
    MPI_Request request;
  };
  std::list<Send> sends_;  // a list: a started send's buffer never moves
};

// Waits for a message, sleeping between polls (20 µs growing to 2 ms): Open MPI's own
// blocking receive spins, which would take a core from the ranks that compute.
Message receive(int from) {
  Message m;
  auto pause = std::chrono::microseconds(20);
  while (!try_receive(from, m)) {
    std::this_thread::sleep_for(pause);
    pause = std::min<std::chrono::microseconds>(2 * pause, 2ms);
  }
  return m;
}

// The next chunk of the work list for a rank of `threads` threads: a third of what
// remains shared among the ranks, at least a trial a thread, at most 64.
class Dispenser {
 public:
  Dispenser(std::size_t size, int ranks) : size_(size), ranks_(ranks) {}
  std::pair<std::size_t, std::size_t> take(int threads) {
    const std::lock_guard lock(m_);
    if (closed_ || next_ == size_) return {next_, next_};
    const std::size_t remaining = size_ - next_, t = static_cast<std::size_t>(std::max(threads, 1));
    const std::size_t n =
        std::min(remaining, std::clamp(remaining / (3 * static_cast<std::size_t>(ranks_)), t, 64 * t));
    next_ += n;
    return {next_ - n, next_};
  }
  void close() {
    const std::lock_guard lock(m_);
    closed_ = true;
  }

 private:
  std::mutex m_;
  std::size_t size_, next_ = 0;
  int ranks_;
  bool closed_ = false;
};

}  // namespace

bool mpi_launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw Error(ErrorCategory::failed_precondition, "MPI could not be started (MPI_Init_thread failed)");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  if (provided < MPI_THREAD_SERIALIZED) {
    // A worker's pipeline sends from its serial sink, on a oneTBB thread.
    if (rank_ == 0)
      std::fprintf(stderr, "poltrack: this MPI library does not allow calls from a thread other than main\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  workers_.resize(static_cast<std::size_t>(ranks_));
}

MpiSession::~MpiSession() {
  if (stop_signal()) return;  // mpirun is ending the job: no handshake, no finalize to wait in
  if (rank_ == 0) {
    try {
      stop_workers();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "poltrack: stopping the worker ranks: %s\n", e.what());
    }
  }
  MPI_Finalize();
}

bool MpiSession::stopped_by_signal() const { return stop_signal() != 0; }

void MpiSession::greet(const ExperimentConfig& cfg) {
  if (greeted_) return;
  for (int w = 1; w < ranks_; ++w) {
    Worker& worker = workers_[static_cast<std::size_t>(w)];
    const Message m = receive(w);
    if (m.tag != kHello) throw Error(ErrorCategory::internal, fmt::format("rank {} spoke out of turn", w));
    Hello h;
    try {
      h = from_bytes<Hello>(m.bytes);
    } catch (const std::exception&) {
      throw Error(ErrorCategory::failed_precondition,
                  fmt::format("rank {} sent a hello this build cannot read: every rank must run the same build", w));
    }
    worker.threads = h.threads;
    worker.host = h.host;
    if (h.revision != git_revision())
      throw Error(ErrorCategory::failed_precondition,
                  fmt::format("rank {} (host {}) runs another poltrack build (revision {}; rank 0 runs {}): every "
                              "rank must run the same build",
                              w, h.host, h.revision, git_revision()));
    if (!h.error.empty()) throw error_of(h.category, fmt::format("rank {} (host {}): {}", w, h.host, h.error));
    if (h.identity != cfg.identity)
      throw Error(ErrorCategory::failed_precondition,
                  fmt::format("rank {} (host {}) reads another configuration (identity {}; rank 0 reads {}): every "
                              "host must see the same configuration and data files",
                              w, h.host, h.identity, cfg.identity));
  }
  greeted_ = true;
}

void MpiSession::stop_workers() {
  for (int w = 1; w < ranks_; ++w) send(w, kStop, {});
  int left = ranks_ - 1;
  while (left > 0) {  // whatever a worker still sends (a hello, results) comes before its bye
    const Message m = receive(MPI_ANY_SOURCE);
    if (m.tag == kBye) --left;
  }
}

int MpiSession::work(const std::function<ExperimentConfig()>& load, int threads) {
  Hello h;
  h.host = host_name();
  h.revision = git_revision();
  h.threads = default_threads(threads);
  ExperimentConfig cfg;
  try {
    cfg = load();
    h.identity = cfg.identity;
  } catch (const std::exception& e) {
    const Failure f = failure_of(e);
    h.error = f.what;
    h.category = f.category;
  }
  send(0, kHello, to_bytes(h));
  if (!h.error.empty()) {  // rank 0 stops at our hello; we wait for its stop
    while (receive(0).tag != kStop) {
    }
    send(0, kBye, {});
    return 0;
  }
  // One pipeline for the worker's whole life: its input takes keys from the chunks rank
  // 0 has sent, its sink hands results back. One thread alone talks to rank 0 (the
  // courier): it takes rank 0's chunks into the queue and starts the sinks' messages,
  // and polls often while a message is under way, so rank 0's receive never waits on
  // this rank's trials.
  std::mutex m;
  std::condition_variable cv, mail_cv;  // keys for the input; mail for the courier
  std::deque<TrialKey> queued;
  std::set<TrialKey> traced;
  std::map<TrialKey, std::size_t> chunk_of;      // the chunk each queued or running key came in
  std::map<std::size_t, std::size_t> remaining;  // its keys not yet finished, by chunk
  std::size_t chunks = 0;
  std::deque<std::pair<Tag, std::string>> outbox;
  bool stop = false, ended = false;  // rank 0 said stop; the pipeline has ended
  std::thread courier([&] {
    PendingSends sends;
    bool broken = false;  // rank 0 has this rank's failure: only its stop is waited for
    const auto fail = [&](const Failure& f) {
      try {
        if (!broken) sends.start(0, kFailed, to_bytes(f));
      } catch (...) {  // nothing left to tell rank 0 with: mpirun's end of the job will
      }
      broken = true;
      const std::lock_guard lock(m);
      queued.clear();
      cv.notify_all();
    };
    for (;;) {
      std::deque<std::pair<Tag, std::string>> mail;
      {
        const std::lock_guard lock(m);
        mail.swap(outbox);
        if (ended && stop && mail.empty()) break;
      }
      Message msg;
      bool got = false;
      try {
        for (auto& [tag, bytes] : mail) {
          if (tag == kFailed) broken = true;
          if (!broken || tag == kFailed) sends.start(0, tag, std::move(bytes));
        }
        sends.progress();
        got = try_receive(0, msg);
        if (got && msg.tag == kStop) {
          const std::lock_guard lock(m);
          stop = true;
          queued.clear();  // what is still queued is not run: rank 0 stops
          cv.notify_all();
        } else if (got && msg.tag == kWork && !broken) {
          const TrialChunk c = from_bytes<TrialChunk>(msg.bytes);
          const std::lock_guard lock(m);
          if (!c.keys.empty()) remaining[++chunks] = c.keys.size();
          for (std::size_t i = 0; i < c.keys.size(); ++i) {
            queued.push_back(c.keys[i]);
            chunk_of[c.keys[i]] = chunks;
            if (c.traced[i]) traced.insert(c.keys[i]);
          }
          cv.notify_all();
        }
      } catch (const std::exception& e) {
        fail(failure_of(e));
      } catch (...) {
        fail({"an unknown failure while talking to rank 0", static_cast<int>(ErrorCategory::internal)});
      }
      if (got || !mail.empty()) continue;
      // Until the sinks have mail: every 250 µs while a send is under way (rank 0 polls
      // each millisecond), else every millisecond — a worker holds a chunk in hand, so
      // nothing is urgent, and each wake-up takes a core from the trials (polling every
      // 20 µs cost a worker of one thread 5000 preemptions a second). An ended pipeline
      // only waits for rank 0's stop.
      std::unique_lock lock(m);
      mail_cv.wait_for(lock, sends.empty() ? std::chrono::microseconds(1000) : std::chrono::microseconds(250),
                       [&] { return !outbox.empty() || (ended && stop); });
    }
    sends.wait_all();
  });
  const auto next = [&](TrialKey& k, const std::atomic<bool>& failing) {
    std::unique_lock lock(m);
    while (!failing.load()) {
      if (!queued.empty()) {
        k = queued.front();
        queued.pop_front();
        return true;
      }
      if (stop) return false;
      cv.wait_for(lock, 1ms);
    }
    return false;
  };
  const auto trace = [&](const TrialKey& k) {
    const std::lock_guard lock(m);
    return traced.count(k) > 0;
  };
  // Results go back in small messages (a traced trial's alone, its trace being large),
  // and whenever a chunk is done, which asks rank 0 for the next.
  ResultBatch out;
  const auto sink = [&](TrialResult&& r) {
    {
      const std::lock_guard lock(m);
      const auto it = chunk_of.find(r.key);
      out.last = --remaining[it->second] == 0;
      if (out.last) remaining.erase(it->second);
      chunk_of.erase(it);
      traced.erase(r.key);
    }
    const bool big = !r.trace.empty();
    out.results.push_back(std::move(r));
    if (big || out.last || out.results.size() >= 32) {
      std::string bytes = to_bytes(out);
      out.results.clear();
      const std::lock_guard lock(m);
      outbox.emplace_back(kResults, std::move(bytes));
      mail_cv.notify_one();
    }
  };
  try {
    run_trials(cfg, next, h.threads, trace, sink);
    // A signal to this rank alone would leave rank 0 waiting for the chunks it dropped.
    throw_if_stopped("this rank's trials in flight were dropped");
  } catch (...) {
    Failure f{"an unknown failure", static_cast<int>(ErrorCategory::internal)};
    try {
      throw;
    } catch (const std::exception& e) {
      f = failure_of(e);
    } catch (...) {
    }
    const std::lock_guard lock(m);
    outbox.emplace_back(kFailed, to_bytes(f));  // rank 0 stops at a failure
  }
  {
    const std::lock_guard lock(m);
    ended = true;
    mail_cv.notify_one();
  }
  courier.join();
  send(0, kBye, {});
  return 0;
}

MpiExecutor::MpiExecutor(MpiSession& session, const ExperimentConfig& cfg, int threads)
    : session_(session), threads_(default_threads(threads)) {
  session_.greet(cfg);
}

ExecutorInfo MpiExecutor::describe() const {
  ExecutorInfo info{"mpi", session_.ranks(), {threads_}, {host_name()}};
  for (int w = 1; w < session_.ranks(); ++w) {
    info.threads.push_back(session_.workers_[static_cast<std::size_t>(w)].threads);
    info.hosts.push_back(session_.workers_[static_cast<std::size_t>(w)].host);
  }
  return info;
}

void MpiExecutor::run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
                      const std::function<bool(const TrialKey&)>& trace,
                      const std::function<void(TrialResult&&)>& sink) {
  if (keys.empty()) return;
  Dispenser work(keys.size(), session_.ranks());
  // Two threads hand results to the sink, one at a time: this rank's own pipeline (its
  // serial stage, as without MPI) and the thread that talks to the workers, which
  // answers a worker's finished chunk with the next one before it stores the results.
  std::mutex sink_m;
  std::size_t delivered = 0;
  std::atomic<bool> stop{false};
  std::exception_ptr talk_error;
  bool sink_failed = false;  // after its first failure the sink sees no more results
  const auto deliver = [&](TrialResult&& r) {
    const std::lock_guard lock(sink_m);
    if (sink_failed) return;
    try {
      sink(std::move(r));
    } catch (...) {
      sink_failed = true;
      stop = true;
      throw;
    }
    ++delivered;
  };
  const auto all_delivered = [&] {
    const std::lock_guard lock(sink_m);
    return delivered == keys.size();
  };
  // The workers' first chunks are dealt before this rank takes any: they are the
  // same chunks however the threads are scheduled (rank 0 may otherwise run nearly
  // the whole work list of small trials before a loaded machine runs this thread).
  std::atomic<bool> dealt{session_.ranks() == 1};
  const auto deal_done = [&dealt] {
    dealt = true;
    dealt.notify_all();
  };
  std::thread talk;
  if (session_.ranks() > 1)
    talk = std::thread([&] {
      PendingSends sends;  // chunks: started, never waited for, while results come in
      try {
        auto send_chunk = [&](int w) {
          const auto [first, last] = work.take(session_.workers_[static_cast<std::size_t>(w)].threads);
          TrialChunk c;
          for (std::size_t i = first; i < last; ++i) {
            c.keys.push_back(keys[i]);
            c.traced.push_back(trace(keys[i]) ? 1 : 0);
          }
          sends.start(w, kWork, to_bytes(c));
        };
        // Two chunks each: the second is there when the first is done.
        for (int round = 0; round < 2; ++round)
          for (int w = 1; w < session_.ranks(); ++w) send_chunk(w);
        deal_done();
        while (!stop.load() && !stop_signal() && !all_delivered()) {
          sends.progress();
          Message msg;
          if (!try_receive(MPI_ANY_SOURCE, msg)) {
            // A worker's results do not wait on this (it sent them with MPI_Isend and
            // goes on), so a poll a millisecond is enough; 20 µs while a chunk goes out.
            std::this_thread::sleep_for(sends.empty() ? std::chrono::microseconds(1000)
                                                      : std::chrono::microseconds(20));
            continue;
          }
          const auto& host = session_.workers_[static_cast<std::size_t>(msg.from)].host;
          if (msg.tag == kFailed) {
            const Failure f = from_bytes<Failure>(msg.bytes);
            throw error_of(f.category, fmt::format("rank {} (host {}): {}", msg.from, host, f.what));
          }
          if (msg.tag != kResults)
            throw Error(ErrorCategory::internal,
                        fmt::format("rank {} sent message {} while trials ran", msg.from, msg.tag));
          ResultBatch r = from_bytes<ResultBatch>(msg.bytes);
          if (r.last) send_chunk(msg.from);
          for (TrialResult& t : r.results) deliver(std::move(t));
        }
      } catch (...) {
        talk_error = std::current_exception();
        stop = true;
        deal_done();
      }
      // The workers' couriers take every message — unless the job is being stopped, when
      // they may be gone (the destructor keeps the buffers).
      if (!stop_signal()) sends.wait_all();
    });
  const auto finish = [&] {
    work.close();
    stop = true;
    if (talk.joinable()) talk.join();
  };
  try {
    std::size_t at = 0, end = 0;  // the chunk this rank's pipeline takes its keys from
    run_trials(
        cfg,
        [&](TrialKey& k, const std::atomic<bool>&) {
          dealt.wait(false);
          if (stop.load() || stop_signal()) return false;
          if (at == end) std::tie(at, end) = work.take(threads_);
          if (at == end) return false;
          k = keys[at++];
          return true;
        },
        threads_, trace, deliver);
    // The workers' last chunks.
    for (auto pause = std::chrono::microseconds(50); !stop.load() && !stop_signal() && !all_delivered();
         pause = std::min<std::chrono::microseconds>(2 * pause, 2ms))
      std::this_thread::sleep_for(pause);
  } catch (...) {
    finish();
    throw;
  }
  finish();
  if (talk_error) std::rethrow_exception(talk_error);
  throw_if_stopped(
      "rank 0 stopped the run (as mpirun or Slurm stop a job that is cancelled or whose rank failed); the "
      "trials committed so far stay in the store, and running the command again resumes");
}

}  // namespace poltrack
