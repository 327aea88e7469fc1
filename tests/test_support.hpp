// Helpers shared by the tests: temporary folders, files, and running the
// poltrack binary with its exit status and output captured.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace poltrack::test {

// A sanitizer build: slower, and its shadow memory takes terabytes of address space
// (no address-space cap applies).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

// A fresh empty folder, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& rel) const { return path_ / rel; }

 private:
  std::filesystem::path path_;
};

void write_text(const std::filesystem::path& p, const std::string& text);
// Every file and folder below `dir` with its content ("<folder>" for a folder), to
// prove nothing there changed.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir);
std::string read_text(const std::filesystem::path& p);

struct Run {
  int status = -1;  // exit status of the process
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the poltrack binary with `args` (a shell-quoted argument string) in `cwd`,
// killed after `timeout_s` seconds (status 124) so that a hang fails the test.
Run run_poltrack(const std::string& args, const std::filesystem::path& cwd, int timeout_s = 240);
// The same with the process's address space capped at `mib` MiB (ulimit -v): a run
// that would take more dies of it, so a test bounds memory whatever the machine.
Run run_poltrack_capped(const std::string& args, const std::filesystem::path& cwd, int mib, int timeout_s = 240);
// Any shell command, the same way (mpirun for the MPI tests).
Run run_command(const std::string& command, const std::filesystem::path& cwd, int timeout_s = 240);

// Column `name` of every data row of a CSV without quoted fields; {"<missing>"} when
// the header has no such column.
std::vector<std::string> csv_column(const std::filesystem::path& file, const std::string& name);

// A small valid experiment (one variant, hybrid with oracle gradient, paper_arcs,
// switching targets), for tests to edit.
std::string small_config(int trials = 3, int periods = 200);

// The trials a results store holds (read-only, while a run may write it); 0 without one.
long long stored_trials(const std::filesystem::path& store);

// Starts the poltrack binary with `args` (argv[1..]) in the background, stdout and
// stderr into `log`; returns its pid (waitpid it).
int spawn_poltrack(const std::vector<std::string>& args, const std::filesystem::path& log);

// Runs the binary so, waits for it, and returns its exit status (-1: killed) and the
// peak resident memory of that process alone (wait4's rusage), in KiB.
struct Measured {
  int status = -1;
  long peak_kib = 0;
};
Measured run_measured(const std::vector<std::string>& args, const std::filesystem::path& log);

}  // namespace poltrack::test
