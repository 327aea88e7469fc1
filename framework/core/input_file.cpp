#include "framework/core/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "framework/core/error.hpp"
#include "framework/core/utf8.hpp"

namespace poltrack {
namespace {

[[noreturn]] void refuse(const std::filesystem::path& path, std::string_view what, std::string_view why) {
  throw Error(ErrorCategory::bad_input,
              fmt::format("{}: cannot read the {}: {}", printable_utf8(path.string()), what, why));
}

std::string_view kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "it is a directory, not a regular file";
  if (S_ISFIFO(mode)) return "it is a FIFO (named pipe), not a regular file";
  if (S_ISSOCK(mode)) return "it is a socket, not a regular file";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "it is a device, not a regular file";
  return "it is not a regular file";
}

}  // namespace

void check_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes) {
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    refuse(path, what, e == ELOOP ? "too many levels of symbolic links (a link loop?)" : std::strerror(e));
  }
  struct stat st {};
  const int rc = ::fstat(fd, &st);
  const int e = errno;
  ::close(fd);
  if (rc != 0) refuse(path, what, std::strerror(e));
  if (!S_ISREG(st.st_mode)) refuse(path, what, kind_of(st.st_mode));
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    refuse(path, what, fmt::format("{} bytes, more than the {} a {} may hold", st.st_size, max_bytes, what));
}

std::string read_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes) {
  std::ifstream in = open_input_file(path, what, max_bytes);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) refuse(path, what, "a read error");
  std::string text = std::move(ss).str();
  if (text.size() > max_bytes) refuse(path, what, fmt::format("more than the {} bytes a {} may hold", max_bytes, what));
  return text;
}

std::ifstream open_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes) {
  check_input_file(path, what, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(path, what, std::strerror(errno));
  return in;
}

}  // namespace poltrack
