// Errors in what a user gave us (config files, command-line values), located by
// file, line and key: poltrack::Error of category bad_input (exit status 2).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "framework/config/tree.hpp"
#include "framework/core/error.hpp"

namespace poltrack {

struct InputError : Error {
  explicit InputError(const std::string& what) : Error(ErrorCategory::bad_input, what) {}
};

// Where in the input a value sits: the file, and the dotted key path to it.
struct Where {
  std::string file;
  std::string path;

  Where child(std::string_view key) const {
    return {file, path.empty() ? std::string(key) : path + "." + std::string(key)};
  }
  Where index(std::size_t i) const { return {file, path + "[" + std::to_string(i) + "]"}; }

  // "file:line:col: key: message" (line and column when the node has them).
  std::string located(const Mark& at, std::string_view message) const;
  [[noreturn]] void fail(const Tree& at, std::string_view message) const;
  [[noreturn]] void fail(const Mark& at, std::string_view message) const;
};

// The closest candidate to `word` if it is a plausible misspelling, else "".
std::string closest_name(std::string_view word, const std::vector<std::string>& candidates);

// "a, b, c"
std::string join_names(const std::vector<std::string>& names);

}  // namespace poltrack
