// YAML text to a configuration tree, once: the only place poltrack reads YAML.
// Every node keeps its line and column for messages.
#pragma once

#include <string>

#include "framework/config/tree.hpp"

namespace poltrack {

// The one document in `text`; `file` names it in messages. Throws InputError for
// text that is not YAML, for more than one document, and for a document that
// expands (through aliases) to more than kMaxTreeNodes values.
Tree parse_yaml(const std::string& text, const std::string& file);

inline constexpr std::size_t kMaxTreeNodes = 1000000;

}  // namespace poltrack
