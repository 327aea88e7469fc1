// YAML text to a configuration tree, once: the only place poltrack reads YAML.
// Every node keeps its line and column for messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "framework/config/tree.hpp"

namespace poltrack {

// The one document in `text`; `file` names it in messages. Throws InputError for
// text that is not UTF-8 or holds a NUL byte, that is not YAML, that holds more than
// one document, or that expands (through aliases) to more than kMaxTreeNodes values.
Tree parse_yaml(const std::string& text, const std::string& file);

inline constexpr std::size_t kMaxTreeNodes = 1000000;
// A configuration file larger than this is refused before it is parsed.
inline constexpr std::uintmax_t kMaxConfigBytes = 16u << 20;

}  // namespace poltrack
