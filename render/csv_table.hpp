// Reading the CSV files poltrack writes (summary.csv, recovery.csv, traces) by column
// name, with every error as "file:line: what is wrong". Fields are separated by commas
// and never quoted (labels, variant names and numbers hold no commas); a trailing '\r'
// is dropped and empty lines are skipped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace poltrack::render {

// "a,b,,c" -> {"a", "b", "", "c"}; a trailing comma gives a trailing empty field.
std::vector<std::string> split_csv_line(std::string_view line);

// A number as poltrack writes it (shortest round-trip, "nan" for undefined); nullopt
// unless the whole text is one.
std::optional<double> parse_number(std::string_view text);
// A decimal integer, the whole text.
std::optional<std::int64_t> parse_integer(std::string_view text);

// A results CSV (a trace of 10^8 periods is ~30 GB) larger than this is refused.
inline constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{1} << 40;

// Streams a CSV file row by row (for files too large to hold, such as traces).
class CsvReader {
 public:
  // `what` names the file in messages ("the trace is empty"). Throws Error (bad_input)
  // "<path>: cannot read the <what>: why" for anything but a regular file, or
  // std::runtime_error "<path>:1: the <what> is empty".
  explicit CsvReader(std::filesystem::path path, std::string what = "file");

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  std::optional<std::size_t> find(std::string_view name) const;
  // Throws "<path>:1: the <what> has no column '<name>'".
  std::size_t column(std::string_view name) const;

  // Advances to the next non-empty row; false at the end of the file. Throws
  // "<path>:<line>: N fields, the header has M".
  bool next();
  std::size_t line() const { return line_; }  // 1-based line of the current row
  const std::vector<std::string>& cells() const { return cells_; }
  const std::string& cell(std::size_t c) const { return cells_.at(c); }
  // Throw "<path>:<line>: column '<name>': '<text>' is not a number" (or "an integer").
  double number(std::size_t c) const;
  std::int64_t integer(std::size_t c) const;
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::filesystem::path path_;
  std::string what_;
  std::ifstream in_;
  std::vector<std::string> header_, cells_;
  std::string buffer_;  // the current line
  std::size_t line_ = 1;
};

// A whole CSV file in memory (summary.csv, recovery.csv: small files).
class CsvTable {
 public:
  // Same errors as CsvReader.
  static CsvTable read(const std::filesystem::path& path, const std::string& what = "file");

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  std::optional<std::size_t> find(std::string_view name) const;
  std::size_t column(std::string_view name) const;  // throws "<path>:1: ... no column"
  std::size_t rows() const { return rows_.size(); }
  std::size_t line(std::size_t row) const { return lines_.at(row); }
  const std::string& cell(std::size_t row, std::size_t c) const { return rows_.at(row).at(c); }
  double number(std::size_t row, std::size_t c) const;
  std::int64_t integer(std::size_t row, std::size_t c) const;
  // Throws std::runtime_error "<path>:<line of row>: what".
  [[noreturn]] void fail(std::size_t row, const std::string& what) const;

 private:
  std::filesystem::path path_;
  std::string what_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

}  // namespace poltrack::render
