#include "framework/core/temp_file.hpp"

#include <unistd.h>

#include <atomic>
#include <string>

namespace poltrack {
namespace {
constexpr std::string_view kMarker = ".poltrack-tmp-";
std::atomic<unsigned long> counter{0};
}  // namespace

std::filesystem::path temp_path_for(const std::filesystem::path& target) {
  const std::string name = "." + target.filename().string() + std::string(kMarker) + std::to_string(::getpid()) + "-" +
                           std::to_string(counter.fetch_add(1));
  return target.has_parent_path() ? target.parent_path() / name : std::filesystem::path(name);
}

bool is_temp_name(std::string_view filename) {
  return filename.size() > 1 && filename.front() == '.' && filename.find(kMarker) != std::string_view::npos;
}

}  // namespace poltrack
