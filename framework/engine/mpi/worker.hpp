// A worker rank's life: hello, then the chunks rank 0 sends, run on one pipeline for
// the whole run, their results shipped back, until rank 0 says stop.
//
// Two sides share the state below under one mutex. The pipeline's input takes keys
// from the queue and its serial sink hands results to the outbox. One thread alone
// talks to rank 0 (the courier): it takes rank 0's chunks into the queue, starts the
// outbox's messages, and polls often while a message is under way, so rank 0's receive
// never waits on this rank's trials.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <utility>

#include "framework/engine/mpi/protocol.hpp"

namespace poltrack::mpi {

class PendingSends;
struct Message;

class WorkerRank {
 public:
  explicit WorkerRank(int threads);
  // Reads the configuration with `load`, says hello and runs until rank 0 says stop.
  int run(const std::function<ExperimentConfig()>& load);

 private:
  Hello hello(const std::function<ExperimentConfig()>& load, ExperimentConfig& cfg) const;
  void run_pipeline(const ExperimentConfig& cfg);

  // The courier.
  void courier();
  bool courier_round(PendingSends& sends);  // false: the courier's work is done
  void take(const Message& msg);
  void take_chunk(const std::string& bytes);
  void fail(PendingSends& sends, const Failure& f);

  // The pipeline's sides.
  bool next(TrialKey& k, const std::atomic<bool>& failing);
  bool traced(const TrialKey& k);
  void sink(TrialResult&& r);
  void post(Tag tag, std::string bytes);

  int threads_;
  std::mutex m_;
  std::condition_variable keys_cv_, mail_cv_;  // keys for the input; mail for the courier
  std::deque<TrialKey> queued_;
  std::set<TrialKey> traced_;
  std::map<TrialKey, std::size_t> chunk_of_;      // the chunk each queued or running key came in
  std::map<std::size_t, std::size_t> remaining_;  // its keys not yet finished, by chunk
  std::size_t chunks_ = 0;
  std::deque<std::pair<Tag, std::string>> outbox_;
  bool stop_ = false, ended_ = false;  // rank 0 said stop; the pipeline has ended
  bool broken_ = false;                // the courier's: rank 0 has this rank's failure
  ResultBatch out_;                    // the serial sink's: results not yet posted
};

}  // namespace poltrack::mpi
