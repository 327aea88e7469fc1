// UTF-8 validation for text that enters poltrack (configuration files, data files),
// so no invalid byte reaches a JSON document, a CSV field or a message.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace poltrack {

// The offset of the first byte that does not belong to well-formed UTF-8 (RFC 3629:
// no overlong forms, no surrogates, nothing above U+10FFFF), or nullopt.
std::optional<std::size_t> first_invalid_utf8(std::string_view text);

// The 1-based line and column (in bytes) of byte `offset` in `text`.
struct TextPosition {
  std::size_t line = 1, column = 1;
};
TextPosition position_of(std::string_view text, std::size_t offset);

// `text` with every invalid byte replaced by U+FFFD: for names that must be shown
// (a file name in a message or in the manifest) even when they are not UTF-8.
std::string printable_utf8(std::string_view text);

}  // namespace poltrack
