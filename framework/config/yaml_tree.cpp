#include "framework/config/yaml_tree.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "framework/config/input_error.hpp"
#include "framework/core/utf8.hpp"

namespace poltrack {
namespace {

Mark mark_of(const YAML::Mark& m) { return m.is_null() ? Mark{} : Mark{m.line, m.column}; }

class Converter {
 public:
  explicit Converter(const std::string& file) : file_(file) {}

  Tree convert(const YAML::Node& n) {
    // Aliases share nodes in yaml-cpp but are copied here, so a small file could
    // expand without bound: count what is built.
    if (++nodes_ > kMaxTreeNodes)
      Where{file_, ""}.fail(mark_of(n.Mark()), fmt::format("the configuration expands to more than {} values "
                                                           "(through YAML aliases?)",
                                                           kMaxTreeNodes));
    const Mark m = mark_of(n.Mark());
    switch (n.Type()) {
      case YAML::NodeType::Undefined:
        return Tree{};
      case YAML::NodeType::Null:
        return Tree::null(m);
      case YAML::NodeType::Scalar:
        return Tree::text(n.Scalar(), m);
      case YAML::NodeType::Sequence: {
        Tree t = Tree::sequence(m);
        for (const auto& item : n) t.push_back(convert(item));
        return t;
      }
      case YAML::NodeType::Map: {
        Tree t = Tree::mapping(m);
        for (const auto& kv : n) {
          Tree key = convert(kv.first);
          t.add(std::move(key), convert(kv.second));
        }
        return t;
      }
    }
    return Tree{};
  }

 private:
  const std::string& file_;
  std::size_t nodes_ = 0;
};

}  // namespace

Tree parse_yaml(const std::string& text, const std::string& file) {
  const Where root{file, ""};
  // Checked before the parser sees it: every later string (keys, labels, JSON) is then valid text.
  if (const auto bad = first_invalid_utf8(text)) {
    const TextPosition at = position_of(text, *bad);
    root.fail(Mark{static_cast<int>(at.line - 1), static_cast<int>(at.column - 1)},
              fmt::format("byte 0x{:02X} is not valid UTF-8 text", static_cast<unsigned char>(text[*bad])));
  }
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    const TextPosition at = position_of(text, nul);
    root.fail(Mark{static_cast<int>(at.line - 1), static_cast<int>(at.column - 1)}, "a NUL byte: not a text file");
  }
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    root.fail(mark_of(e.mark), "not valid YAML: " + e.msg);
  }
  if (docs.size() > 1)
    root.fail(mark_of(docs[1].Mark()),
              fmt::format("the file holds {} YAML documents; a configuration is one", docs.size()));
  if (docs.empty()) return Tree{};
  return Converter(file).convert(docs.front());
}

}  // namespace poltrack
