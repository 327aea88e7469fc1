// A format-neutral configuration tree. A YAML file is converted to one once
// (config/yaml_tree.hpp), and a JSON file or a dictionary from another front end
// can be built the same way; schemas, sweeps and the experiment loader read only
// this, so every source configures a plugin with the same checks and messages.
//
// A node is missing, null, a scalar, a sequence or a mapping, and remembers where
// it was written (its Mark: line and column, 0-based; unknown for built values).
// Scalars keep what the source gave: text as written (YAML), or a typed number,
// integer or flag (JSON, a dictionary, a normalized options tree). Mappings keep
// their entries in order, keys as scalar nodes with their own marks.
// A Tree is a plain value: copy it freely; reading is thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace poltrack {

struct Mark {
  int line = -1;    // 0-based; -1 when unknown
  int column = -1;  // 0-based
  bool known() const { return line >= 0; }
};

class Tree {
 public:
  enum class Kind : std::uint8_t { missing, null, scalar, sequence, mapping };
  using Scalar = std::variant<std::string, double, std::int64_t, bool>;

  Tree() = default;  // missing: a key that is not there
  static Tree null(Mark m = {});
  static Tree text(std::string s, Mark m = {});
  static Tree number(double x, Mark m = {});
  static Tree integer(std::int64_t x, Mark m = {});
  static Tree flag(bool b, Mark m = {});
  static Tree sequence(Mark m = {});
  static Tree mapping(Mark m = {});

  // Builders; push_back on a sequence, add on a mapping.
  Tree& push_back(Tree item);
  Tree& add(Tree key, Tree value);
  Tree& add(std::string key, Tree value) { return add(text(std::move(key)), std::move(value)); }

  Kind kind() const { return kind_; }
  bool defined() const { return kind_ != Kind::missing; }
  bool is_null() const { return kind_ == Kind::null; }
  bool is_scalar() const { return kind_ == Kind::scalar; }
  bool is_sequence() const { return kind_ == Kind::sequence; }
  bool is_mapping() const { return kind_ == Kind::mapping; }
  Mark mark() const { return mark_; }
  // A sequence's or a mapping's identity (0 for other nodes): unique per node built,
  // shared by its copies, so a sweep list found in one copy of a section (an overlay,
  // a strategy entry) is found again in another.
  std::uint64_t id() const { return id_; }

  // A scalar's value as the source gave it.
  const Scalar& scalar() const { return scalar_; }
  // A scalar as text: text as written, numbers in shortest round-trip form, flags
  // as true/false; "" for anything else.
  std::string text() const;

  // Items of a sequence, entries of a mapping (0 for anything else).
  std::size_t size() const { return items_.size(); }
  const Tree& operator[](std::size_t i) const { return items_[i]; }  // sequence item or mapping value
  const Tree& key(std::size_t i) const { return keys_[i]; }          // mapping key
  // The value of the first entry whose key's text is `k`, or nullptr.
  const Tree* find(std::string_view k) const;

 private:
  Kind kind_ = Kind::missing;
  Mark mark_;
  std::uint64_t id_ = 0;
  Scalar scalar_;
  std::vector<Tree> keys_;   // mapping keys, parallel to items_
  std::vector<Tree> items_;  // sequence items or mapping values
};

// A scalar's value in the two forms schemas parse: text the way a YAML 1.2 core
// schema reads numbers and flags (1e3, .inf, true/yes/on ...), or typed.
bool scalar_to_double(const Tree::Scalar& s, double& out);
bool scalar_to_flag(const Tree::Scalar& s, bool& out);

}  // namespace poltrack
