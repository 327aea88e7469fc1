// The reader of measured SOP series (plants/sop_series.hpp): both formats, every
// kind of malformed file located by file and line, and a random round trip.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "framework/config/input_error.hpp"
#include "plants/sop_series.hpp"
#include "tests/test_support.hpp"

using poltrack::parse_sop_series;
using poltrack::SopSeries;
using poltrack::Stokes;

namespace {

// The first lines of a real PAX1000 long-term export (the degree signs in UTF-8).
const std::string kPaxHead =
    "Device : ;PAX1000IR2\n"
    "Serial Number : ;M00693781\n"
    "Firmware Version : ;1.0.13\n"
    "Software Version : ;1.3.1907.145\n"
    "Wavelength [nm] : ;1345\n"
    "Basic Sample Rate [Hz] : ;100\n"
    "Operating Mode : ;1 revolution for one measurement, 1024 points for FFT\n"
    "\n";
const std::string kPaxColumns =
    "Time[date hh:mm:ss] ; Elapsed Time [hh:mm:ss:ms]; Normalized s 1 ; Normalized s 2 ; Normalized s 3 ; "
    "S 0 [mW]; S 1 [mW]; S 2 [mW]; S 3 [mW]; Azimuth[\xC2\xB0] ; Ellipticity[\xC2\xB0] ; DOP[%] ; DOCP[%] ; "
    "DOLP[%] ; Power[mW] ; Pol Power[mW] ; Unpol Power[mW] ; Power[dBm] ; Pol Power[dBm] ; Unpol Power[dBm] ; "
    "Power-Split-Ratio ; Phase Difference[\xC2\xB0] ; Warning\n";
const std::string kPaxRows =
    "2023-07-20 13:01:10.00;0.00:00:00:054;-0.23;0.97;-0.03;11.99;-2.699;11.17;-0.3313;51.79;-0.83;95.84;2.76;"
    "95.80;11.99;11.5;0.4988;10.790;10.605;-3.021;0.38;-1.70;\n"
    "2023-07-20 13:01:10.02;0.00:00:00:074;-0.23;0.97;-0.03;12;-2.698;11.17;-0.3324;51.79;-0.83;95.83;2.77;95.79;"
    "12;11.5;0.5002;10.790;10.605;-3.009;0.38;-1.70;\n";

// The message of the InputError parsing `text` throws; "" (and a failure) if none.
std::string error_of(const std::string& text, const std::string& file = "data.csv") {
  try {
    parse_sop_series(text, file);
  } catch (const poltrack::InputError& e) {
    EXPECT_EQ(poltrack::exit_status(e), 2);
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

// Whether parsing `text` fails with a message containing `part` (the message shown when not).
testing::AssertionResult fails_with(const std::string& text, const std::string& part,
                                    const std::string& file = "data.csv") {
  const std::string message = error_of(text, file);
  if (message.find(part) != std::string::npos) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "message: \"" << message << "\"\nexpected to contain: \"" << part << "\"";
}

void expect_unit(const Stokes& s) { EXPECT_NEAR(s.norm(), 1.0, 1e-15); }

}  // namespace

TEST(SopSeries, PlainCsvWithHeader) {
  const SopSeries r = parse_sop_series("t,s1,s2,s3\n0,1,0,0\n0.5,0,1,0\n1.25,0,0,-1\n", "data.csv");
  EXPECT_EQ(r.format, "csv");
  ASSERT_EQ(r.t.size(), 3u);
  ASSERT_EQ(r.s.size(), 3u);
  EXPECT_EQ(r.t, (std::vector<double>{0.0, 0.5, 1.25}));
  EXPECT_EQ(r.s[0], Stokes(1, 0, 0));
  EXPECT_EQ(r.s[1], Stokes(0, 1, 0));
  EXPECT_EQ(r.s[2], Stokes(0, 0, -1));
}

TEST(SopSeries, PlainCsvWithoutHeaderAndUnnormalizedVectors) {
  // Raw Stokes values in mW, and t[0] need not be 0.
  const SopSeries r = parse_sop_series("-3.5,3,4,0\n-3,0,0,2e-3\n7,1e308,-1e308,0\n", "data.csv");
  ASSERT_EQ(r.t.size(), 3u);
  EXPECT_EQ(r.t, (std::vector<double>{-3.5, -3.0, 7.0}));
  EXPECT_NEAR((r.s[0] - Stokes(0.6, 0.8, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.s[1] - Stokes(0, 0, 1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.s[2] - Stokes(1, -1, 0) / std::sqrt(2.0)).norm(), 0.0, 1e-15);
  for (const Stokes& s : r.s) expect_unit(s);
}

TEST(SopSeries, HeaderWithSpacesCommentsAndBlankLines) {
  const SopSeries r = parse_sop_series(
      "# measured on the bench\n\n  t , s1 ,s2,  s3  \n# a comment between rows\n0, 1, 0, 0\n\n \t\n1 ,0 ,1 ,0 \n",
      "data.csv");
  EXPECT_EQ(r.t, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(r.s[1], Stokes(0, 1, 0));
  // Skipped lines still count for the line numbers.
  EXPECT_TRUE(fails_with("# c\n\nt,s1,s2,s3\n# c\n0,1,0,0\n1,0,x,0\n", "data.csv:6: s2 is not a number: 'x'"));
}

TEST(SopSeries, WindowsLineEndings) {
  const SopSeries r = parse_sop_series("t,s1,s2,s3\r\n0,1,0,0\r\n1,0,1,0\r\n\r\n", "data.csv");
  EXPECT_EQ(r.t, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(r.s[1], Stokes(0, 1, 0));
  EXPECT_TRUE(fails_with("t,s1,s2,s3\r\n0,1,0,0\r\n0,0,1,0\r\n", "data.csv:3: time does not increase (0 after 0)"));
}

TEST(SopSeries, Pax1000Export) {
  const SopSeries r = parse_sop_series(kPaxHead + kPaxColumns + kPaxRows, "pax.csv");
  EXPECT_EQ(r.format, "pax1000");
  ASSERT_EQ(r.t.size(), 2u);
  EXPECT_EQ(r.t[0], 0.054);
  EXPECT_EQ(r.t[1], 0.074);
  const Stokes expected = Stokes(-0.23, 0.97, -0.03).normalized();
  for (const Stokes& s : r.s) {
    expect_unit(s);
    EXPECT_NEAR((s - expected).norm(), 0.0, 1e-15);
  }
}

TEST(SopSeries, Pax1000Variants) {
  // Latin-1 degree signs, another spelling of the columns, decimal commas, no day
  // part in the elapsed time, irregular sampling, rows with fewer trailing fields.
  const std::string text =
      "Device : ;PAX1000IR2\r\n\r\n"
      "Time[date hh:mm:ss];ELAPSED  TIME [hh:mm:ss:ms];normalized s1;Normalized S 2;Normalized  s 3;Azimuth[\xB0]\r\n"
      "x;00:00:01:005;-0,23;0,97;-0,03;51,79\r\n"
      "x;00:00:01:500;1;0;0\r\n"
      "x;25:00:00:000;0;0,6;0,8;1;2;3;\r\n";
  const SopSeries r = parse_sop_series(text, "pax.csv");
  EXPECT_EQ(r.t, (std::vector<double>{1.005, 1.5, 90000.0}));
  EXPECT_NEAR((r.s[0] - Stokes(-0.23, 0.97, -0.03).normalized()).norm(), 0.0, 1e-15);
  EXPECT_EQ(r.s[1], Stokes(1, 0, 0));
  EXPECT_NEAR((r.s[2] - Stokes(0, 0.6, 0.8)).norm(), 0.0, 1e-15);
  // Days: 1.02:03:04:005 = 93784.005 s.
  const SopSeries d = parse_sop_series(
      "Elapsed Time;Normalized s 1;Normalized s 2;Normalized s 3\n0.00:00:00:000;1;0;0\n1.02:03:04:005;0;1;0\n",
      "pax.csv");
  EXPECT_EQ(d.format, "pax1000");
  EXPECT_EQ(d.t, (std::vector<double>{0.0, 93784.005}));
}

TEST(SopSeries, BadNumber) {
  EXPECT_TRUE(fails_with("t,s1,s2,s3\n0,1,0,0\n1,0,abc,0\n", "data.csv:3: s2 is not a number: 'abc'"));
  EXPECT_TRUE(fails_with("0,1,0,0\n0.5x,0,1,0\n", "data.csv:2: t is not a number: '0.5x'"));
  EXPECT_TRUE(fails_with("0,1,0,0\n1,0,1,\n", "data.csv:2: s3 is not a number: ''"));
  // A decimal comma only in the PAX format, where ',' is no separator.
  EXPECT_TRUE(fails_with("0,1,0,0\n1;0;1;0\n", "data.csv:2: 1 column, expected 4"));
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + "x;0.00:00:00:054;-0.23;0.9.7;0;\n",
                         "pax.csv:10: Normalized s 2 is not a number: '0.9.7'", "pax.csv"));
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + "x;0.00:00:00:54.1;-0.23;0.97;0;\n",
                         "pax.csv:10: elapsed time is not D.HH:MM:SS:mmm: '0.00:00:00:54.1'", "pax.csv"));
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + "x;0.00:61:00:054;-0.23;0.97;0;\n", "pax.csv:10: elapsed time is not",
                         "pax.csv"));
}

TEST(SopSeries, NonFiniteNumbers) {
  EXPECT_TRUE(fails_with("0,1,0,0\n1,inf,0,0\n", "data.csv:2: s1 is not finite: 'inf'"));
  EXPECT_TRUE(fails_with("0,1,0,0\nnan,1,0,0\n", "data.csv:2: t is not finite: 'nan'"));
  EXPECT_TRUE(fails_with("0,1,0,0\n1,0,-1e999,0\n", "data.csv:2: s2 is out of the range of a double: '-1e999'"));
}

TEST(SopSeries, NonIncreasingTime) {
  EXPECT_TRUE(fails_with("0,1,0,0\n0.5,1,0,0\n0.5,0,1,0\n", "data.csv:3: time does not increase (0.5 after 0.5)"));
  EXPECT_TRUE(fails_with("0,1,0,0\n0.5,1,0,0\n0.25,0,1,0\n", "data.csv:3: time does not increase (0.25 after 0.5)"));
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + kPaxRows + "x;0.00:00:00:074;1;0;0;\n",
                         "pax.csv:12: time does not increase (0.074 after 0.074)", "pax.csv"));
}

TEST(SopSeries, ZeroStokesVector) {
  EXPECT_TRUE(fails_with("0,1,0,0\n1,0,0,0\n", "data.csv:2: zero Stokes vector"));
  EXPECT_TRUE(fails_with("0,1,0,0\n1,1e-7,-1e-7,0\n", "data.csv:2: zero Stokes vector"));
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + "x;0.00:00:00:054;0,00;-0;0;\n", "pax.csv:10: zero Stokes vector",
                         "pax.csv"));
}

TEST(SopSeries, TooFewSamples) {
  EXPECT_EQ(error_of("t,s1,s2,s3\n0,1,0,0\n"), "data.csv: 1 sample, at least 2 needed");
  EXPECT_EQ(error_of(""), "data.csv: 0 samples, at least 2 needed");
  EXPECT_EQ(error_of("# only a comment\n\nt,s1,s2,s3\n"), "data.csv: 0 samples, at least 2 needed");
  EXPECT_EQ(error_of(kPaxHead + kPaxColumns + kPaxRows.substr(0, kPaxRows.find('\n') + 1), "pax.csv"),
            "pax.csv: 1 sample, at least 2 needed");
}

TEST(SopSeries, MissingColumn) {
  std::string columns = kPaxColumns;
  columns.replace(columns.find("Normalized s 2"), 14, "Normalised s 2");
  EXPECT_TRUE(
      fails_with(kPaxHead + columns + kPaxRows, "pax.csv:9: no column 'Normalized s 2' in the header", "pax.csv"));
  EXPECT_TRUE(fails_with("Device : ;PAX1000IR2\n\nTime;Normalized s 1;Normalized s 2;Normalized s 3\n",
                         "pax.csv:3: no column 'Elapsed Time' in the header", "pax.csv"));
  EXPECT_TRUE(fails_with("Device : ;PAX1000IR2\nWavelength [nm] : ;1345\n",
                         "pax.csv:2: the file ends before the PAX1000 column header", "pax.csv"));
  // A row that stops before the last needed column.
  EXPECT_TRUE(fails_with(kPaxHead + kPaxColumns + "x;0.00:00:00:054;-0.23;0.97\n",
                         "pax.csv:10: 4 fields, expected at least 5 (up to the column 'Normalized s 3')", "pax.csv"));
}

TEST(SopSeries, WrongColumnCount) {
  EXPECT_TRUE(fails_with("t,s1,s2,s3\n0,1,0,0\n1,0,1\n", "data.csv:3: 3 columns, expected 4 (t, s1, s2, s3)"));
  EXPECT_TRUE(fails_with("0,1,0,0\n1,0,1,0,\n", "data.csv:2: 5 columns, expected 4 (t, s1, s2, s3)"));
  EXPECT_TRUE(fails_with("0,1,0\n1,0,1,0\n", "data.csv:1: 3 columns, expected 4"));
}

TEST(SopSeries, GarbageHeader) {
  EXPECT_TRUE(
      fails_with("time,s1,s2,s3\n0,1,0,0\n1,0,1,0\n", "data.csv:1: neither the header t,s1,s2,s3 nor a sample"));
  EXPECT_TRUE(fails_with("# c\nt,s1,s2\n0,1,0,0\n1,0,1,0\n", "data.csv:2: neither the header"));
  EXPECT_TRUE(fails_with("T,S1,S2,S3\n0,1,0,0\n1,0,1,0\n", "data.csv:1: neither the header"));
  // Only the first line may be the header.
  EXPECT_TRUE(fails_with("0,1,0,0\nt,s1,s2,s3\n1,0,1,0\n", "data.csv:2: t is not a number: 't'"));
}

TEST(SopSeries, ALineTooLongOrANulByteIsRefusedAtItsLine) {
  EXPECT_TRUE(
      fails_with("0,1,0,0\n" + std::string((1 << 20) + 1, '1') + "\n", "data.csv:2: a line longer than 1048576"));
  EXPECT_TRUE(fails_with(std::string("0,1,0,0\n1,0,1\0,0\n", 14) + std::string(3, '\0'), "data.csv:2: a NUL byte"));
  // A line of exactly the limit is a line.
  EXPECT_TRUE(fails_with("0,1,0,0\n" + std::string(1 << 20, '1') + "\n", "data.csv:2: 1 column, expected 4"));
  // The byte-order mark and comments before a PAX1000 export's settings.
  const SopSeries r = parse_sop_series("\xEF\xBB\xBF# exported\n" + kPaxHead + kPaxColumns + kPaxRows, "pax.csv");
  EXPECT_EQ(r.format, "pax1000");
  EXPECT_EQ(r.t.size(), 2u);
}

TEST(SopSeries, QuotedContentIsShortAndPrintable) {
  const std::string field = "\x01\xC3\xA9" + std::string(100, 'y');
  const std::string message = error_of("0,1,0,0\n1,0," + field + ",0\n", "d\xFF.csv");
  const std::string quote = "'???" + std::string(37, 'y') + "'";
  EXPECT_NE(message.find("2: s2 is not a number: " + quote), std::string::npos) << message;
  EXPECT_EQ(message.find('\x01'), std::string::npos);
  EXPECT_NE(message.find("d\xEF\xBF\xBD.csv:2:"), std::string::npos) << "the file name as valid UTF-8";
}

TEST(SopSeries, RandomRoundTrip) {
  std::mt19937_64 rng(20230720);
  std::normal_distribution<double> normal;
  std::exponential_distribution<double> gap(1e3);
  std::vector<double> t;
  std::vector<Stokes> s;
  std::string text = "t,s1,s2,s3\n";
  double now = std::uniform_real_distribution<double>(-10.0, 10.0)(rng);
  for (int i = 0; i < 5000; ++i) {
    now += gap(rng) + 1e-9;
    const Stokes v = Stokes(normal(rng), normal(rng), normal(rng)).normalized();
    t.push_back(now);
    s.push_back(v);
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", now, v.x(), v.y(), v.z());
  }
  const SopSeries r = parse_sop_series(text, "random.csv");
  ASSERT_EQ(r.t.size(), t.size());
  EXPECT_EQ(r.t, t);
  for (std::size_t i = 0; i < s.size(); ++i) {
    // The values are read back exactly; normalizing a unit vector again moves it by an ulp at most.
    EXPECT_EQ(r.s[i], s[i].normalized()) << i;
    EXPECT_NEAR((r.s[i] - s[i]).norm(), 0.0, 1e-15) << i;
  }
}

TEST(SopSeries, ReadsAFile) {
  poltrack::test::TempDir dir;
  const auto file = dir / "pax.csv";
  poltrack::test::write_text(file, kPaxHead + kPaxColumns + kPaxRows);
  const SopSeries r = poltrack::read_sop_series(file);
  EXPECT_EQ(r.format, "pax1000");
  EXPECT_EQ(r.t, (std::vector<double>{0.054, 0.074}));

  const auto bad = dir / "bad.csv";
  poltrack::test::write_text(bad, "0,1,0,0\n1,0,zz,0\n");
  try {
    poltrack::read_sop_series(bad);
    ADD_FAILURE() << "no error";
  } catch (const poltrack::InputError& e) {
    EXPECT_EQ(std::string(e.what()), bad.string() + ":2: s2 is not a number: 'zz'");
  }
}

TEST(SopSeries, MissingFile) {
  poltrack::test::TempDir dir;
  const auto file = dir / "absent.csv";
  try {
    poltrack::read_sop_series(file);
    ADD_FAILURE() << "no error";
  } catch (const poltrack::Error& e) {
    EXPECT_EQ(e.category(), poltrack::ErrorCategory::bad_input);
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("SOP series file"), std::string::npos) << e.what();
  }
  // A folder is no file either.
  EXPECT_THROW(poltrack::read_sop_series(dir.path()), poltrack::Error);
}
