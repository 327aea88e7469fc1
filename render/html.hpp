// The few pieces of HTML the report is made of: escaped text and tables. Everything
// the report writes passes through html_escape, so a label or a path holding '<' or
// '&' stays text.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace poltrack::render {

// `text` with &, <, >, " and ' as entities: safe inside elements and quoted attributes.
std::string html_escape(std::string_view text);

// A table whose header and cells are HTML already (escaped by the caller).
struct HtmlTable {
  std::string caption;  // HTML; none when empty
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string css_class;  // of the <table>; none when empty
  std::string html() const;
};

}  // namespace poltrack::render
