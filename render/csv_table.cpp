#include "render/csv_table.hpp"

#include <fmt/format.h>

#include <charconv>

#include <stdexcept>
#include <system_error>
#include "framework/core/input_file.hpp"
#include "framework/core/utf8.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.emplace_back(line.substr(start));
      break;
    }
    out.emplace_back(line.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

std::optional<double> parse_number(std::string_view s) {
  double x = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

std::optional<std::int64_t> parse_integer(std::string_view s) {
  std::int64_t x = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

namespace {

std::optional<std::size_t> find_in(const std::vector<std::string>& header, std::string_view name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

// split_csv_line into `cells`, reusing its strings' storage (a row of a wide table
// costs no allocation once the first row has sized them).
void split_into(std::string_view line, std::vector<std::string>& cells) {
  std::size_t n = 0, start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view field =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (n == cells.size()) cells.emplace_back();
    cells[n++].assign(field.data(), field.size());
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  cells.resize(n);
}

bool read_line(std::ifstream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

}  // namespace

CsvReader::CsvReader(fs::path path, std::string what)
    : path_(std::move(path)), what_(std::move(what)), in_(open_input_file(path_, what_, kMaxCsvBytes)) {
  std::string line;
  if (!read_line(in_, line) || line.empty())
    throw std::runtime_error(fmt::format("{}:1: the {} is empty", path_.string(), what_));
  header_ = split_csv_line(line);
}

std::optional<std::size_t> CsvReader::find(std::string_view name) const { return find_in(header_, name); }

std::size_t CsvReader::column(std::string_view name) const {
  if (const auto c = find(name)) return *c;
  throw std::runtime_error(fmt::format("{}:1: the {} has no column '{}'", path_.string(), what_, name));
}

bool CsvReader::next() {
  while (read_line(in_, buffer_)) {
    ++line_;
    if (buffer_.empty()) continue;
    split_into(buffer_, cells_);
    if (cells_.size() != header_.size())
      fail(fmt::format("{} fields, the header has {}", cells_.size(), header_.size()));
    return true;
  }
  cells_.clear();
  return false;
}

double CsvReader::number(std::size_t c) const {
  if (const auto x = parse_number(cells_.at(c))) return *x;
  fail(fmt::format("column '{}': '{}' is not a number", header_.at(c), cells_.at(c)));
}

std::int64_t CsvReader::integer(std::size_t c) const {
  if (const auto x = parse_integer(cells_.at(c))) return *x;
  fail(fmt::format("column '{}': '{}' is not an integer", header_.at(c), cells_.at(c)));
}

void CsvReader::fail(const std::string& what) const {
  throw std::runtime_error(printable_utf8(fmt::format("{}:{}: {}", path_.string(), line_, what)));
}

CsvTable CsvTable::read(const fs::path& path, const std::string& what) {
  CsvReader r(path, what);
  CsvTable t;
  t.path_ = path;
  t.what_ = what;
  t.header_ = r.header();
  while (r.next()) {
    t.rows_.push_back(r.cells());
    t.lines_.push_back(r.line());
  }
  return t;
}

std::optional<std::size_t> CsvTable::find(std::string_view name) const { return find_in(header_, name); }

std::size_t CsvTable::column(std::string_view name) const {
  if (const auto c = find(name)) return *c;
  throw std::runtime_error(fmt::format("{}:1: the {} has no column '{}'", path_.string(), what_, name));
}

double CsvTable::number(std::size_t row, std::size_t c) const {
  if (const auto x = parse_number(cell(row, c))) return *x;
  fail(row, fmt::format("column '{}': '{}' is not a number", header_.at(c), cell(row, c)));
}

std::int64_t CsvTable::integer(std::size_t row, std::size_t c) const {
  if (const auto x = parse_integer(cell(row, c))) return *x;
  fail(row, fmt::format("column '{}': '{}' is not an integer", header_.at(c), cell(row, c)));
}

void CsvTable::fail(std::size_t row, const std::string& what) const {
  throw std::runtime_error(printable_utf8(fmt::format("{}:{}: {}", path_.string(), lines_.at(row), what)));
}

}  // namespace poltrack::render
