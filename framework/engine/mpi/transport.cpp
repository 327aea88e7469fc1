#include "framework/engine/mpi/transport.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <thread>

namespace poltrack::mpi {
namespace {

using namespace std::chrono_literals;

// The message's length as MPI counts it; beyond an int, a clear error.
int message_size(const std::string& bytes, int to) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX))
    throw Error(ErrorCategory::internal,
                fmt::format("a message of {} bytes to rank {} is beyond what MPI sends at once; trace fewer trials",
                            bytes.size(), to));
  return static_cast<int>(bytes.size());
}

}  // namespace

void send(int to, Tag tag, const std::string& bytes) {
  MPI_Send(bytes.data(), message_size(bytes, to), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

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

Message receive(int from) {
  Message m;
  auto pause = std::chrono::microseconds(20);
  while (!try_receive(from, m)) {
    std::this_thread::sleep_for(pause);
    pause = std::min<std::chrono::microseconds>(2 * pause, 2ms);
  }
  return m;
}

PendingSends::~PendingSends() {
  if (!sends_.empty()) new std::list<Send>(std::move(sends_));  // NOLINT: kept on purpose
}

void PendingSends::start(int to, Tag tag, std::string bytes) {
  const int size = message_size(bytes, to);
  sends_.push_back({std::move(bytes), MPI_REQUEST_NULL});
  Send& s = sends_.back();
  MPI_Isend(s.bytes.data(), size, MPI_BYTE, to, tag, MPI_COMM_WORLD, &s.request);
}

void PendingSends::progress() {
  for (auto it = sends_.begin(); it != sends_.end();) {
    int done = 0;
    MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
    it = done ? sends_.erase(it) : std::next(it);
  }
}

void PendingSends::wait_all() {
  for (auto pause = std::chrono::microseconds(10); progress(), !sends_.empty();) {
    std::this_thread::sleep_for(pause);
    pause = std::min<std::chrono::microseconds>(2 * pause, 1ms);
  }
}

}  // namespace poltrack::mpi
