// Point-to-point bytes between ranks over MPI_COMM_WORLD: blocking and started sends,
// and receives that poll with short sleeps instead of Open MPI's busy wait, so a
// waiting rank leaves its core to the ranks that compute.
#pragma once

#include <mpi.h>

#include <list>
#include <string>

#include "framework/engine/mpi/protocol.hpp"

namespace poltrack::mpi {

struct Message {
  int from = -1, tag = 0;
  std::string bytes;
};

void send(int to, Tag tag, const std::string& bytes);
// Takes a waiting message from `from` (or MPI_ANY_SOURCE) into `m`, if there is one.
bool try_receive(int from, Message& m);
// Waits for a message, sleeping between polls (20 µs growing to 2 ms).
Message receive(int from);

// Sends started and gone on from (MPI_Isend): the threads keep computing while the
// receiver takes the bytes, and a sender that waits sleeps instead of spinning in
// MPI_Send.
class PendingSends {
 public:
  PendingSends() = default;
  PendingSends(const PendingSends&) = delete;
  PendingSends& operator=(const PendingSends&) = delete;
  // A send that never completes (its receiver died) keeps its buffer: the process ends
  // without MPI_Finalize then, and MPI may still read it.
  ~PendingSends();

  void start(int to, Tag tag, std::string bytes);
  // Moves the sends on; drops the finished ones.
  void progress();
  bool empty() const { return sends_.empty(); }
  void wait_all();

 private:
  struct Send {
    std::string bytes;
    MPI_Request request;
  };
  std::list<Send> sends_;  // a list: a started send's buffer never moves
};

}  // namespace poltrack::mpi
