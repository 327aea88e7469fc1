#include "framework/config/yaml_tree.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <vector>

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

// Where each document starts, without building it. yaml-cpp 0.7's LoadAll never
// ends on some malformed text (a lone ","): it reports one empty document after
// another without reading on. So documents are counted here, two at most.
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& m) override { starts.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

void check_one_document(const std::string& text, const Where& root) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts docs;
  if (!parser.HandleNextDocument(docs) || !parser.HandleNextDocument(docs)) return;
  const YAML::Mark second = docs.starts.size() > 1 ? docs.starts[1] : YAML::Mark::null_mark();
  const bool stuck =
      docs.starts.size() < 2 || (second.line == docs.starts[0].line && second.column == docs.starts[0].column);
  if (stuck) root.fail(mark_of(second), "not valid YAML: no document can be read here");
  root.fail(mark_of(second), "the file holds more than one YAML document; a configuration is one");
}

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
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
    check_one_document(text, root);
  } catch (const YAML::ParserException& e) {
    root.fail(mark_of(e.mark), "not valid YAML: " + e.msg);
  }
  if (!doc.IsDefined()) return Tree{};
  return Converter(file).convert(doc);
}

}  // namespace poltrack
