// Opening the files a user points poltrack at (configurations, traces, results
// exports). Only regular files are read — a FIFO or a device would block or never
// end — and only up to a size the caller names, so no input can hang the program or
// exhaust its memory. Every failure is a bad_input Error naming the file and why.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace poltrack {

// Throws unless `path` names a readable regular file (symbolic links followed) of
// at most `max_bytes`; `what` names it in messages ("configuration file").
void check_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes);

// The whole file, after check_input_file.
std::string read_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes);

// A stream on the file, after check_input_file (for files read row by row).
std::ifstream open_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes);

}  // namespace poltrack
