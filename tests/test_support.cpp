#include "tests/test_support.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace poltrack::test {
namespace fs = std::filesystem;

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "poltrack-test-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void write_text(const fs::path& p, const std::string& text) {
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[e.path().lexically_relative(dir).string()] = e.is_regular_file() ? read_text(e.path()) : "<folder>";
  return out;
}

Run run_poltrack(const std::string& args, const fs::path& cwd, int timeout_s) {
  return run_command("'" POLTRACK_BINARY "' " + args, cwd, timeout_s);
}

Run run_poltrack_capped(const std::string& args, const fs::path& cwd, int mib, int timeout_s) {
  // prlimit (util-linux, essential on Debian): `timeout` runs a program, not a shell's ulimit.
  return run_command(
      "prlimit --as=" + std::to_string(static_cast<long long>(mib) << 20) + " -- '" POLTRACK_BINARY "' " + args, cwd,
      timeout_s);
}

Run run_command(const std::string& command, const fs::path& cwd, int timeout_s) {
  TempDir capture;
  const fs::path out = capture / "stdout", err = capture / "stderr";
  const std::string cmd = "cd '" + cwd.string() + "' && timeout -k 5 " + std::to_string(timeout_s) + " " + command +
                          " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

namespace {
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

std::vector<std::string> csv_column(const fs::path& file, const std::string& name) {
  std::istringstream in(read_text(file));
  std::string line;
  std::getline(in, line);
  const auto header = split_fields(line);
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) return {"<missing>"};
  std::vector<std::string> out;
  while (std::getline(in, line)) out.push_back(split_fields(line)[static_cast<std::size_t>(it - header.begin())]);
  return out;
}

long long stored_trials(const fs::path& store) {
  if (!fs::exists(store)) return 0;
  sqlite3* h = nullptr;
  long long n = 0;
  if (sqlite3_open_v2(store.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(h, 1000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(h, "SELECT count(*) FROM trials", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
  }
  sqlite3_close(h);
  return n;
}

std::string small_config(int trials, int periods) {
  std::ostringstream s;
  s << "experiment: small\n"
       "seed: 7\n"
       "trials: "
    << trials
    << "\n"
       "periods: "
    << periods
    << "\n"
       "period: 1.0e-6\n"
       "traces: [0, 1]\n"
       "scenario:\n"
       "  start_sop: [0, 0, 1]\n"
       "  drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}\n"
       "  targets: {plant: switching, every: 20, order: random}\n"
       "  device:\n"
       "    stages:\n"
       "      - {v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}\n"
       "    v_limit: 70\n"
       "  polarimeter: {noise: 0}\n"
       "  calibration: {error_mean: -0.05, error_sd: 0.1}\n"
       "strategies:\n"
       "  - {strategy: hybrid, gradient: oracle, eps: 0.1}\n"
       "  - {strategy: hybrid, label: hybrid-measured, gradient: measured}\n";
  return s.str();
}

int spawn_poltrack(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv{const_cast<char*>(POLTRACK_BINARY)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, POLTRACK_BINARY, &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

Measured run_measured(const std::vector<std::string>& args, const fs::path& log) {
  Measured m;
  const int pid = spawn_poltrack(args, log);
  if (pid < 0) return m;
  int status = 0;
  struct rusage ru {};
  if (::wait4(pid, &status, 0, &ru) != pid) return m;
  m.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  m.peak_kib = ru.ru_maxrss;
  return m;
}

}  // namespace poltrack::test
