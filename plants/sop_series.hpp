// Measured SOP time series, the input of the `replay` drift plant: a plain CSV of
// `t,s1,s2,s3` rows or the long-term export of a Thorlabs PAX1000 polarimeter, told
// apart by their content. Every problem in a file is one InputError
// "FILE:LINE: what is wrong" (exit status 2), so a user can fix the file from the
// message alone; no input, however hostile, makes the reader crash, hang or
// allocate more than the samples it holds.
#pragma once

#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "framework/core/stokes.hpp"

namespace poltrack {

struct SopSeries {
  std::vector<double> t;  // s, strictly increasing, t[0] may be any finite value
  std::vector<Stokes> s;  // unit Stokes vectors (normalized on reading)
  std::string format;     // "csv" or "pax1000"
};

// Reads a plain CSV or a Thorlabs PAX1000 long-term export; the format is detected from the content.
// The file is refused by its size before it is read, and by its first bad line without the rest.
SopSeries read_sop_series(const std::filesystem::path& file);

// The same from a stream; `file` is used only for messages.
SopSeries parse_sop_series(std::istream& in, const std::string& file);

// The same from text already in memory; `file` is used only for messages.
SopSeries parse_sop_series(std::string_view text, const std::string& file);

}  // namespace poltrack
