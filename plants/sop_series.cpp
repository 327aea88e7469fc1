// The reader of measured SOP time series (plants/sop_series.hpp). Two formats:
//
//  - plain CSV: one `t,s1,s2,s3` row per line (t in seconds), an optional first
//    line `t,s1,s2,s3` naming the columns, '#' comments and blank lines skipped;
//  - the long-term export of a Thorlabs PAX1000: the device's settings as
//    `Key : ;value` lines up to a blank line, a ';'-separated column header, then a
//    row per measurement, of which we keep the elapsed time and the three normalized
//    Stokes components (the other columns are derived from them or unrelated).
//
// The file is read a line at a time (at most kMaxLineBytes each), so a broken file is
// refused at its first bad line without the rest being read, and a file of NUL bytes
// at its first megabyte. Each line is walked as string_views: no list of its fields is
// built. The only allocations are the line buffer and the samples, at most
// kMaxSamples of them.
#include "plants/sop_series.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <istream>
#include <optional>
#include <streambuf>
#include <system_error>
#include <utility>
#include <vector>

#include "framework/config/input_error.hpp"
#include "framework/core/input_file.hpp"
#include "framework/core/utf8.hpp"

namespace poltrack {
namespace {

constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{512} << 20;
constexpr std::size_t kMaxSamples = 50'000'000;
// A PAX1000 row is about 200 bytes.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
// A shorter vector names no direction: the polarimeter saw no light.
constexpr double kMinNorm = 1e-6;
constexpr std::size_t kQuoteChars = 40;
constexpr std::size_t npos = std::string_view::npos;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank(std::string_view line) { return trim(line).empty(); }

// File content in a message: short, and plain ASCII, so that no byte of a broken
// file garbles a terminal or makes the message invalid UTF-8.
std::string quoted(std::string_view s) {
  std::string out = "'";
  for (const char c : s.substr(0, kQuoteChars)) {
    const auto u = static_cast<unsigned char>(c);
    out += u >= 0x20 && u < 0x7f ? c : '?';
  }
  return out + "'";
}

std::string_view plural(std::size_t n) { return n == 1 ? "" : "s"; }

// The pieces of `text` between separators, one at a time.
class Splitter {
 public:
  Splitter(std::string_view text, char sep) : rest_(text), sep_(sep) {}

  bool next(std::string_view& piece) {
    if (done_) return false;
    const std::size_t p = rest_.find(sep_);
    if (p == npos) {
      piece = rest_;
      done_ = true;
    } else {
      piece = rest_.substr(0, p);
      rest_.remove_prefix(p + 1);
    }
    return true;
  }
  bool done() const { return done_; }

 private:
  std::string_view rest_;
  char sep_;
  bool done_ = false;
};

// The file as messages name it.
struct Source {
  std::string file;

  [[noreturn]] void fail(std::size_t line, std::string_view what) const {
    throw InputError(fmt::format("{}:{}: {}", file, line, what));
  }
  [[noreturn]] void fail(std::string_view what) const { throw InputError(fmt::format("{}: {}", file, what)); }
};

// The lines of a stream without the '\r' of a Windows line end (nor a leading UTF-8
// byte-order mark, as Windows tools write), numbered from 1. A final '\n' ends the
// last line rather than starting an empty one, so no message points past the end.
// A line stays valid until the next is read; unread() hands the last one out again.
class Lines {
 public:
  Lines(std::istream& in, const Source& src) : in_(in), src_(src), buffer_(kMaxLineBytes + 1) {}

  bool next(std::string_view& line) {
    if (std::exchange(again_, false)) {
      line = last_;
      return true;
    }
    in_.getline(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    const auto n = static_cast<std::size_t>(in_.gcount());
    if (in_.bad()) src_.fail(number_ + 1, "a read error");
    if (in_.fail() && !in_.eof())
      src_.fail(number_ + 1, fmt::format("a line longer than {} bytes: not a text file of samples", kMaxLineBytes));
    if (n == 0 && in_.eof()) return false;
    line = std::string_view(buffer_.data(), in_.eof() ? n : n - 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (++number_ == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
    if (line.find('\0') != npos) src_.fail(number_, "a NUL byte: not a text file");
    last_ = line;
    return true;
  }
  void unread() { again_ = true; }
  bool next_nonblank(std::string_view& line) {
    while (next(line))
      if (!is_blank(line)) return true;
    return false;
  }
  std::size_t number() const { return number_; }

 private:
  std::istream& in_;
  const Source& src_;
  std::vector<char> buffer_;
  std::string_view last_;
  bool again_ = false;
  std::size_t number_ = 0;
};

// A stream on text already in memory, without copying it.
class ViewBuffer : public std::streambuf {
 public:
  explicit ViewBuffer(std::string_view text) {
    char* p = const_cast<char*>(text.data());  // only read: the get area
    setg(p, p, p + text.size());
  }
};

// The four values of a sample: the time, then s1, s2, s3.
using Fields = std::array<std::string_view, 4>;
using Columns = std::array<std::size_t, 4>;

// Keeps the trimmed fields of `line` at `columns` and returns how many fields it has.
std::size_t pick_fields(std::string_view line, char sep, const Columns& columns, Fields& out) {
  Splitter fields(line, sep);
  std::string_view f;
  std::size_t i = 0;
  while (fields.next(f)) {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k] == i) out[k] = trim(f);
    ++i;
  }
  return i;
}

enum class NumberStatus { ok, not_a_number, out_of_range, not_finite };

// All of `field` as a double. With `decimal_comma`, "-0,23" reads as -0.23: a PAX
// export from a localized Windows writes that, which ';' as separator allows.
NumberStatus parse_number(std::string_view field, bool decimal_comma, double& x) {
  std::string copy;
  if (decimal_comma && field.find(',') != npos) {
    copy.assign(field);
    std::replace(copy.begin(), copy.end(), ',', '.');
    field = copy;
  }
  if (field.empty()) return NumberStatus::not_a_number;
  const char* end = field.data() + field.size();
  const auto [p, ec] = std::from_chars(field.data(), end, x);
  if (p != end || ec == std::errc::invalid_argument) return NumberStatus::not_a_number;
  if (ec == std::errc::result_out_of_range) return NumberStatus::out_of_range;
  return std::isfinite(x) ? NumberStatus::ok : NumberStatus::not_finite;
}

double number(const Source& src, std::size_t line, std::string_view name, std::string_view field, bool decimal_comma) {
  double x = 0.0;
  switch (parse_number(field, decimal_comma, x)) {
    case NumberStatus::ok:
      return x;
    case NumberStatus::not_a_number:
      src.fail(line, fmt::format("{} is not a number: {}", name, quoted(field)));
    case NumberStatus::out_of_range:
      src.fail(line, fmt::format("{} is out of the range of a double: {}", name, quoted(field)));
    case NumberStatus::not_finite:
      src.fail(line, fmt::format("{} is not finite: {}", name, quoted(field)));
  }
  src.fail(line, "unknown number status");
}

// The direction of `raw`. Its length is taken on raw scaled by its largest component,
// so that no square overflows or underflows: a file may hold unnormalized Stokes
// values (in mW, say) of any finite size.
Stokes unit_stokes(const Source& src, std::size_t line, const Stokes& raw) {
  const double m = raw.cwiseAbs().maxCoeff();
  if (m == 0.0 || m * (raw / m).norm() < kMinNorm)
    src.fail(line, fmt::format("zero Stokes vector (norm below {})", kMinNorm));
  Stokes out;
  // Cannot fail on a finite vector this long; the fallback is never used.
  normalize_sop(raw, raw, out);
  return out;
}

// The samples as they are read, with the checks both formats share.
class Collector {
 public:
  Collector(const Source& src, std::string format) : src_(src) { series_.format = std::move(format); }

  void add(std::size_t line, double t, const Stokes& raw) {
    if (series_.t.size() == kMaxSamples) src_.fail(line, fmt::format("more than {} samples", kMaxSamples));
    if (!series_.t.empty() && !(t > series_.t.back()))
      src_.fail(line, fmt::format("time does not increase ({} after {})", t, series_.t.back()));
    series_.s.push_back(unit_stokes(src_, line, raw));
    series_.t.push_back(t);
  }

  SopSeries finish() {
    const std::size_t n = series_.t.size();
    if (n < 2) src_.fail(fmt::format("{} sample{}, at least 2 needed", n, plural(n)));
    return std::move(series_);
  }

 private:
  const Source& src_;
  SopSeries series_;
};

// --- plain CSV ---

constexpr Columns kCsvColumns = {0, 1, 2, 3};
constexpr Fields kCsvHeader = {"t", "s1", "s2", "s3"};

// Whether `field` begins like a number: a first line that does not is meant as a header.
bool starts_like_number(std::string_view field) {
  double x = 0.0;
  return !field.empty() && std::from_chars(field.data(), field.data() + field.size(), x).ptr != field.data();
}

SopSeries parse_csv(Lines& lines, const Source& src) {
  Collector out(src, "csv");
  std::string_view line;
  bool first = true;
  while (lines.next(line)) {
    const std::string_view body = trim(line);
    if (body.empty() || body.front() == '#') continue;
    const std::size_t at = lines.number();
    Fields f;
    const std::size_t n = pick_fields(body, ',', kCsvColumns, f);
    if (std::exchange(first, false)) {
      if (n == 4 && f == kCsvHeader) continue;
      if (!starts_like_number(f[0]))
        src.fail(at, fmt::format("neither the header t,s1,s2,s3 nor a sample: {}", quoted(body)));
    }
    if (n != 4) src.fail(at, fmt::format("{} column{}, expected 4 (t, s1, s2, s3)", n, plural(n)));
    const double t = number(src, at, "t", f[0], false);
    const Stokes raw(number(src, at, "s1", f[1], false), number(src, at, "s2", f[2], false),
                     number(src, at, "s3", f[3], false));
    out.add(at, t, raw);
  }
  return out.finish();
}

// --- PAX1000 long-term export ---

struct PaxColumn {
  std::string_view key;   // lower case, without whitespace
  std::string_view name;  // as the PAX software writes it
  bool prefix;            // "Elapsed Time [hh:mm:ss:ms]": the unit varies
};
constexpr std::array<PaxColumn, 4> kPaxColumns = {{{"elapsedtime", "Elapsed Time", true},
                                                   {"normalizeds1", "Normalized s 1", false},
                                                   {"normalizeds2", "Normalized s 2", false},
                                                   {"normalizeds3", "Normalized s 3", false}}};

bool is_key_value(std::string_view line) { return line.find(" : ;") != npos; }
bool names_elapsed_time(std::string_view line) { return line.find("Elapsed Time") != npos; }

// Whether the file is a PAX1000 export, from its first line that is neither blank nor
// a '#' comment (left for the parser): an export opens with the device's settings
// ("Device : ;PAX1000IR2") or with its column header.
bool is_pax1000(Lines& lines) {
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view body = trim(line);
    if (body.empty() || body.front() == '#') continue;
    lines.unread();
    return is_key_value(body) || names_elapsed_time(body);
  }
  return false;
}

// Whether a header field names `column`, whatever the case and the spacing (the
// PAX software's versions differ in both).
bool names_column(std::string_view field, const PaxColumn& column) {
  std::size_t k = 0;
  for (const char c : field) {
    if (is_space(c)) continue;
    if (k == column.key.size()) return column.prefix;
    const char lower = c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
    if (lower != column.key[k++]) return false;
  }
  return k == column.key.size();
}

// The column header row, after the device's settings, which end at a blank line.
std::string_view pax_header_row(Lines& lines, const Source& src) {
  std::string_view line;
  if (!lines.next_nonblank(line)) src.fail(lines.number(), "the file ends before the PAX1000 column header");
  if (!is_key_value(line) || names_elapsed_time(line)) return line;
  while (lines.next(line) && !is_blank(line))
    if (names_elapsed_time(line)) return line;  // no blank line before the header
  if (!lines.next_nonblank(line)) src.fail(lines.number(), "the file ends before the PAX1000 column header");
  return line;
}

Columns pax_columns(std::string_view header, std::size_t line, const Source& src) {
  Columns c;
  c.fill(npos);
  Splitter fields(header, ';');
  std::string_view f;
  for (std::size_t i = 0; fields.next(f); ++i)
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c[k] == npos && names_column(f, kPaxColumns[k])) c[k] = i;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c[k] == npos) src.fail(line, fmt::format("no column '{}' in the header", kPaxColumns[k].name));
  return c;
}

// Only ASCII digits, at most `max_digits` of them (so the value cannot overflow).
std::optional<std::int64_t> digits(std::string_view s, std::size_t max_digits) {
  if (s.empty() || s.size() > max_digits) return std::nullopt;
  std::int64_t v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

// "D.HH:MM:SS:mmm" (days.hours:minutes:seconds:milliseconds) or "HH:MM:SS:mmm", in
// seconds. Counted in whole milliseconds, so "0.00:00:00:054" is exactly 0.054.
std::optional<double> elapsed_seconds(std::string_view s) {
  std::int64_t days = 0;
  const std::size_t dot = s.find('.');
  const bool has_days = dot != npos;
  if (has_days) {
    const auto d = digits(s.substr(0, dot), 9);
    if (!d) return std::nullopt;
    days = *d;
    s.remove_prefix(dot + 1);
  }
  // Without the day part the hours may run past 24.
  const std::array<std::size_t, 4> widths = {has_days ? std::size_t{2} : std::size_t{9}, 2, 2, 3};
  std::array<std::int64_t, 4> v{};
  Splitter parts(s, ':');
  std::string_view p;
  std::size_t n = 0;
  while (parts.next(p)) {
    if (n == v.size()) return std::nullopt;
    const auto x = digits(p, widths[n]);
    if (!x) return std::nullopt;
    v[n++] = *x;
  }
  const auto [h, m, sec, ms] = v;
  if (n != v.size() || (has_days && h >= 24) || m >= 60 || sec >= 60) return std::nullopt;
  const std::int64_t total_ms = (((days * 24 + h) * 60 + m) * 60 + sec) * 1000 + ms;
  return static_cast<double>(total_ms) / 1000.0;
}

SopSeries parse_pax1000(Lines& lines, const Source& src) {
  Collector out(src, "pax1000");
  // Two statements: the header row must be found before its line number is taken.
  const std::string_view header = pax_header_row(lines, src);
  const Columns cols = pax_columns(header, lines.number(), src);
  const std::size_t last = static_cast<std::size_t>(std::max_element(cols.begin(), cols.end()) - cols.begin());
  std::string_view line;
  while (lines.next(line)) {
    if (is_blank(line)) continue;
    const std::size_t at = lines.number();
    Fields f;
    const std::size_t n = pick_fields(line, ';', cols, f);
    if (n <= cols[last])
      src.fail(at, fmt::format("{} field{}, expected at least {} (up to the column '{}')", n, plural(n), cols[last] + 1,
                               kPaxColumns[last].name));
    const std::optional<double> t = elapsed_seconds(f[0]);
    if (!t) src.fail(at, fmt::format("elapsed time is not D.HH:MM:SS:mmm: {}", quoted(f[0])));
    Stokes raw;
    for (int k = 0; k < 3; ++k) raw[k] = number(src, at, kPaxColumns[k + 1].name, f[k + 1], true);
    out.add(at, *t, raw);
  }
  return out.finish();
}

}  // namespace

SopSeries read_sop_series(const std::filesystem::path& file) {
  std::ifstream in = open_input_file(file, "SOP series file", kMaxFileBytes);
  return parse_sop_series(in, file.string());
}

SopSeries parse_sop_series(std::istream& in, const std::string& file) {
  const Source src{printable_utf8(file)};
  Lines lines(in, src);
  return is_pax1000(lines) ? parse_pax1000(lines, src) : parse_csv(lines, src);
}

SopSeries parse_sop_series(std::string_view text, const std::string& file) {
  ViewBuffer buffer(text);
  std::istream in(&buffer);
  return parse_sop_series(in, file);
}

}  // namespace poltrack
