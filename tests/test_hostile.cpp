// The hostile-input suite: what a careless user or an attacker who controls the
// configuration, the command line or the results folder might do. Each case
// asserts the exit status, that the one-line message names the file (and line
// where there is one), and that nothing was written and nothing of the user's lost.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace poltrack::test;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

// A refusal: exit 2, one line naming `file`, and no results folder `out` made.
void expect_refused(const poltrack::test::Run& r, const std::string& file, const fs::path& out,
                    const std::string& why) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, file)) << r.err;
  EXPECT_TRUE(contains(r.err, why)) << r.err;
  EXPECT_FALSE(fs::exists(out)) << out;
}

void sql(const fs::path& db, const std::string& statement) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(h, statement.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(h);
}

void overwrite(const fs::path& file, std::uintmax_t offset, std::size_t n, char byte) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  const std::string junk(n, byte);
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

const std::string kConfig = small_config(3, 60);

}  // namespace

// --- inputs that are not configuration files --------------------------------------

TEST(HostileInput, AFifoIsRefusedWithoutWaitingForAWriter) {
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "c.yaml").c_str(), 0644), 0);
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path(), 30);
  expect_refused(r, "c.yaml", dir / "out", "FIFO");
}

TEST(HostileInput, ADeviceIsRefused) {
  TempDir dir;
  const poltrack::test::Run r = run_poltrack("run /dev/zero --out out", dir.path(), 30);
  expect_refused(r, "/dev/zero", dir / "out", "device");
}

TEST(HostileInput, ASymlinkLoopIsABadInputNotAnInternalError) {
  TempDir dir;
  fs::create_symlink("b.yaml", dir / "a.yaml");
  fs::create_symlink("a.yaml", dir / "b.yaml");
  const poltrack::test::Run r = run_poltrack("run a.yaml --out out", dir.path());
  expect_refused(r, "a.yaml", dir / "out", "symbolic links");
}

TEST(HostileInput, AHugeFileIsRefusedBeforeItIsRead) {
  TempDir dir;
  write_text(dir / "c.yaml", "x");
  fs::resize_file(dir / "c.yaml", std::uintmax_t{64} << 20);  // sparse: 64 MiB of NUL bytes
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path(), 30);
  expect_refused(r, "c.yaml", dir / "out", "bytes");
}

TEST(HostileInput, BytesThatAreNotUtf8AreLocated) {
  TempDir dir;
  write_text(dir / "c.yaml", edit(kConfig, "experiment: small", "experiment: small\ndescription: \"caf\xe9\""));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  expect_refused(r, "c.yaml:2:", dir / "out", "UTF-8");
}

TEST(HostileInput, ANulByteIsLocated) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig + std::string("# a\0b\n", 6));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  expect_refused(r, "c.yaml:", dir / "out", "NUL");
}

TEST(HostileInput, ASecondYamlDocumentIsRefused) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig + "---\nexperiment: other\n");
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  expect_refused(r, "c.yaml:", dir / "out", "more than one YAML document");
}

TEST(HostileInput, ALoneCommaEndsInAnError) {
  TempDir dir;
  write_text(dir / "c.yaml", ",");  // yaml-cpp's LoadAll never ended on it (found by fuzz_config)
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path(), 30);
  expect_refused(r, "c.yaml", dir / "out", "YAML");
}

TEST(HostileInput, TwentyThousandKeysAreCheckedInLinearTime) {
  TempDir dir;
  std::string many = kConfig + "scenario_notes:\n";
  for (int i = 0; i < 20000; ++i) many += "  k" + std::to_string(i) + ": 1\n";
  write_text(dir / "c.yaml", many);
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path(), 30);  // quadratic took 39 s
  expect_refused(r, "c.yaml:", dir / "out", "scenario_notes");
}

TEST(HostileInput, NamesThatWouldLeaveTheFolderAreRefused) {
  TempDir dir;
  write_text(dir / "a.yaml", edit(kConfig, "experiment: small", "experiment: ../../escape"));
  expect_refused(run_poltrack("run a.yaml", dir.path()), "a.yaml:", dir / "results", "experiment");
  write_text(dir / "b.yaml", edit(kConfig, "label: hybrid-measured", "label: ../../escape"));
  expect_refused(run_poltrack("run b.yaml --out out", dir.path()), "b.yaml:", dir / "out", "label");
  EXPECT_FALSE(fs::exists(dir.path().parent_path() / "escape"));
}

TEST(HostileInput, AnExperimentNameTooLongForTheFileSystemLeavesNoFolder) {
  TempDir dir;
  write_text(dir / "c.yaml", edit(kConfig, "experiment: small", "experiment: " + std::string(300, 'a')));
  expect_refused(run_poltrack("run c.yaml", dir.path()), "c.yaml:1:", dir / "results", "longer than 100");
}

TEST(HostileInput, AnOutPathTooLongLeavesNoParentBehind) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  const poltrack::test::Run r = run_poltrack("run c.yaml --out made/" + std::string(300, 'b') + "/x", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot create the results folder")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "made"));
}

TEST(HostileInput, AnOutPathThatIsNotUtf8StillGivesAValidManifest) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(2, 30));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out \"$(printf 'o\\377')\"", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = read_text(dir / "o\xff" / "manifest.json");
  const nlohmann::json j = nlohmann::json::parse(text);  // valid UTF-8 JSON, or this throws
  EXPECT_TRUE(contains(j.at("command_line").get<std::string>(), "o\xEF\xBF\xBD"));
}

// --- sizes ------------------------------------------------------------------------

TEST(HostileSize, ASweepOverTheLimitIsRefusedBeforeItIsBuilt) {
  TempDir dir;
  write_text(dir / "c.yaml", edit(edit(kConfig, "speed: 6283.185307179586", "speed: {from: 1, to: 2, steps: 5000}"),
                                  "noise: 0", "noise: {from: 0, to: 0.1, steps: 5000}"));
  const poltrack::test::Run r =
      run_poltrack("run c.yaml --out out", dir.path(), 30);  // 25 million points: bad_alloc before
  expect_refused(r, "c.yaml:", dir / "out", "at most 100000");
}

TEST(HostileSize, AnIntegerRangeGivesIntegers) {
  TempDir dir;
  write_text(dir / "c.yaml", edit(edit(small_config(1, 20), "every: 20", "every: {from: 1, to: 100, steps: 100}"),
                                  "traces: [0, 1]", "traces: []"));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;  // 14.000000000000002 was refused as not an integer
  const auto every = csv_column(dir / "out" / "summary.csv", "targets.every");
  EXPECT_EQ(every.size(), 200u);
  EXPECT_NE(std::find(every.begin(), every.end(), "14"), every.end());
}

TEST(HostileSize, ABillionTracedTrialsAreRefusedByTheMemoryEstimate) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  const poltrack::test::Run r = run_poltrack("run c.yaml --trials 1000000000 --out out", dir.path(), 30);
  expect_refused(r, "c.yaml", dir / "out", "memory");
}

// A job array's shard of a billion trials holds a thousand: its keys, its store's index
// and its exports cost that thousand, as the estimate says (every key of the point was
// built before the shard filter: std::bad_alloc, or 16.8 GB of the science suite).
TEST(HostileSize, AShardOfABillionTrialsCostsOnlyItsShare) {
  if (kSanitized) GTEST_SKIP() << "a sanitizer's shadow memory cannot run under an address-space cap";
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  for (const auto& [shard, last] : {std::pair{"1/1000000", "999000000"}, std::pair{"1000000/1000000", "999999999"}}) {
    const std::string out = std::string("out") + (shard[0] == '1' && shard[1] == '/' ? "1" : "N");
    for (int pass = 0; pass < 2; ++pass) {  // the second resumes: every trial found in the store
      const poltrack::test::Run r =
          run_poltrack_capped("run c.yaml --trials 1000000000 --quiet --shard " + std::string(shard) + " --out " + out,
                              dir.path(), 512, 120);
      ASSERT_EQ(r.status, 0) << shard << ": " << r.err;
      EXPECT_EQ(stored_trials(dir / out / "results.sqlite"), 2000) << shard;
    }
    const std::vector<std::string> trials = csv_column(dir / out / "trials.csv", "trial");
    ASSERT_EQ(trials.size(), 2000u);
    EXPECT_EQ(trials.back(), last) << shard;
  }
}

// A thousand sweep points replaying one recording share one reading of it: the run's
// peak memory is that of the same sweep with a synthetic drift, plus about one copy of
// the file (each point read and kept its own: 500 MB here, 4.3 GB for 20 000 points).
// The margin is the results a run holds until it commits them (up to a batch of 256,
// 7 MB), which depends on timing; measured: +3 MB.
TEST(HostileSize, AThousandReplayPointsShareOneReadingOfTheFile) {
  if (kSanitized) GTEST_SKIP() << "peak memory is measured on the plain build";
  TempDir dir;
  fs::copy_file(POLTRACK_SOURCE_DIR "/experiments/data/fiber_drift.csv", dir / "drift.csv");
  auto config = [](const std::string& name, const std::string& drift) {
    return "experiment: " + name +
           "\nperiods: 50\n"
           "scenario:\n"
           "  drift: " +
           drift +
           "\n"
           "  targets: {plant: switching}\n"
           "  polarimeter: {noise: {from: 0.001, to: 0.1, steps: 1000}}\n"
           "strategies:\n"
           "  - {strategy: hybrid}\n";
  };
  write_text(dir / "replay.yaml",
             config("replay", "{plant: replay, file: drift.csv, time_scale: 1.0e4, start: random}"));
  write_text(dir / "synthetic.yaml", config("synthetic", "{plant: paper_arcs}"));
  std::map<std::string, long> peak;
  for (const std::string name : {"synthetic", "replay"}) {
    const Measured m = run_measured(
        {"run", (dir / (name + ".yaml")).string(), "--trials", "1", "--quiet", "--out", (dir / name).string()},
        dir / (name + ".log"));
    ASSERT_EQ(m.status, 0) << read_text(dir / (name + ".log"));
    EXPECT_EQ(csv_column(dir / name / "summary.csv", "point").size(), 1000u);
    peak[name] = m.peak_kib;
  }
  EXPECT_LT(peak["replay"], peak["synthetic"] + 32 * 1024)
      << "KiB: replay " << peak["replay"] << ", synthetic " << peak["synthetic"];
}

// A recording is read a line at a time: a file of 500 MiB of NUL bytes, or one broken
// on its second line, is refused at that line with its number, within a few MB (it
// was read whole first: 521 MB).
TEST(HostileSize, AHugeBrokenRecordingIsRefusedAtItsFirstBadLineWithoutReadingTheRest) {
  TempDir dir;
  write_text(dir / "nul.csv", "");
  write_text(dir / "broken.csv", "0,1,0,0\nnot a sample\n");
  for (const std::string name : {"nul.csv", "broken.csv"})
    fs::resize_file(dir / name, std::uintmax_t{500} << 20);  // sparse: the rest NUL bytes
  for (const auto& [name, why] : {std::pair{"nul.csv", "nul.csv:1: a line longer than"},
                                  std::pair{"broken.csv", "broken.csv:2: 1 column, expected 4"}}) {
    write_text(dir / "c.yaml", edit(kConfig, "drift: {plant: paper_arcs, speed: 6283.185307179586, every: 5}",
                                    std::string("drift: {plant: replay, file: ") + name + "}"));
    const Measured m = run_measured({"run", (dir / "c.yaml").string(), "--out", (dir / "out").string()}, dir / "log");
    const std::string err = read_text(dir / "log");
    EXPECT_EQ(m.status, 2) << err;
    EXPECT_TRUE(contains(err, why)) << err;
    EXPECT_EQ(lines(err), 1u) << err;
    EXPECT_FALSE(fs::exists(dir / "out"));
    if (!kSanitized) {
      EXPECT_LT(m.peak_kib, 64 * 1024) << name;
    }
  }
}

// A value the models cannot take is refused by its range, before any trial (1e308 V
// passed, overflowed the estimates to inf, and the export failed after the run with a
// raw JSON library message; the store kept the bad trials).
TEST(HostileSize, AnOverflowingCalibrationErrorIsRefusedByItsRange) {
  TempDir dir;
  for (const auto& [from, to] : {std::pair{"calibration: {error_mean: -0.05, error_sd: 0.1}",
                                           "calibration: {error_mean: -0.05, error_sd: 1e308}"},
                                 std::pair{"v_pi: -10.5", "v_pi: -1e300"}}) {
    write_text(dir / "c.yaml", edit(kConfig, from, to));
    expect_refused(run_poltrack("run c.yaml --out out", dir.path(), 30), "c.yaml:", dir / "out", "<= 10000");
  }
}

TEST(HostileSize, AHundredMillionPeriodTraceIsRefusedByTheEstimate) {
  TempDir dir;
  write_text(dir / "c.yaml", edit(kConfig, "periods: 60", "periods: 100000000"));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path(), 30);
  expect_refused(r, "c.yaml", dir / "out", "limits.memory");
}

TEST(HostileSize, TheDiskLimitIsConfigurable) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig + "limits: {disk: 0.001}\n");
  expect_refused(run_poltrack("run c.yaml --out out", dir.path()), "c.yaml", dir / "out", "limits.disk");
  write_text(dir / "d.yaml", kConfig + "limits: {disk: 100}\n");
  EXPECT_EQ(run_poltrack("run d.yaml --out out", dir.path()).status, 0);
}

TEST(HostileSize, AnEnormousNloptStepIsRefusedAndALargeOneEnds) {
  TempDir dir;
  const std::string nlopt = edit(small_config(1, 40), "- {strategy: hybrid, gradient: oracle, eps: 0.1}",
                                 "- {strategy: nlopt, label: n, step: STEP}");
  write_text(dir / "a.yaml", edit(nlopt, "STEP", "1e308"));
  expect_refused(run_poltrack("run a.yaml --out out", dir.path(), 30), "a.yaml:", dir / "out", "step");
  write_text(dir / "b.yaml", edit(nlopt, "STEP", "1e4"));
  EXPECT_EQ(run_poltrack("run b.yaml --out out", dir.path(), 60).status, 0);  // COBYLA looped forever on 1e308
}

// --- the results folder -------------------------------------------------------------

TEST(HostileFolder, AFolderOfTheUsersIsNeitherWrittenNorClearedByForce) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  fs::create_directories(dir / "mine" / "traces");
  write_text(dir / "mine" / "notes.txt", "my notes");
  write_text(dir / "mine" / "traces" / "a.txt", "my trace");
  write_text(dir / "mine" / "summary.csv", "my summary");
  const auto before = snapshot(dir / "mine");
  for (const char* force : {"", " --force"}) {
    const poltrack::test::Run r = run_poltrack(std::string("run c.yaml --out mine") + force, dir.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "did not write")) << r.err;
    EXPECT_EQ(snapshot(dir / "mine"), before) << force;
  }
}

TEST(HostileFolder, ForceRemovesOnlyPoltracksOwnFiles) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  ASSERT_EQ(run_poltrack("run c.yaml --out out", dir.path()).status, 0);
  write_text(dir / "out" / "notes.txt", "mine");
  fs::create_directories(dir / "out" / "traces" / "own");
  write_text(dir / "out" / "traces" / "own" / "x.txt", "mine too");
  write_text(dir / "other.yaml", edit(kConfig, "seed: 7", "seed: 8"));
  const poltrack::test::Run r = run_poltrack("run other.yaml --out out --force", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(dir / "out" / "notes.txt"), "mine");
  EXPECT_EQ(read_text(dir / "out" / "traces" / "own" / "x.txt"), "mine too");
  EXPECT_EQ(csv_column(dir / "out" / "trials.csv", "seed").front(), "8");
}

// Every refusal names what it is about: the folder a disk limit is measured on, and a
// file given where a results folder is meant.
TEST(HostileFolder, EveryRefusalNamesTheFolder) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  const poltrack::test::Run r = run_poltrack("run c.yaml --out /proc/poltrack_x", dir.path(), 30);
  EXPECT_EQ(r.status, 2) << r.err;
  for (const char* part : {"c.yaml:", "into /proc/poltrack_x", "the file system of /proc)"})
    EXPECT_TRUE(contains(r.err, part)) << r.err;
  write_text(dir / "a_file", "mine");
  for (const char* command : {"render a_file", "repair a_file"}) {
    const poltrack::test::Run f = run_poltrack(command, dir.path(), 30);
    EXPECT_EQ(f.status, 2) << command;
    EXPECT_TRUE(contains(f.err, "a_file: not a")) << f.err;
    EXPECT_EQ(read_text(dir / "a_file"), "mine");
  }
}

TEST(HostileFolder, AnotherSqliteDatabaseIsNotTakenForAStore) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  fs::create_directories(dir / "out");
  sql(dir / "out" / "results.sqlite", "CREATE TABLE mine(x); INSERT INTO mine VALUES(42);");
  const std::string before = read_text(dir / "out" / "results.sqlite");
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "not a poltrack results store")) << r.err;
  EXPECT_TRUE(read_text(dir / "out" / "results.sqlite") == before) << "the database was changed";
}

TEST(HostileFolder, ASecondRunIsToldWhichProcessHoldsTheFolder) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  fs::create_directories(dir / "out");
  // This process plays the first run: it holds the lock as poltrack does.
  const int fd = ::open((dir / "out" / ".poltrack.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string pid = std::to_string(::getpid());
  ASSERT_EQ(::write(fd, pid.data(), pid.size()), static_cast<ssize_t>(pid.size()));
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "another poltrack run is using this folder (pid " + pid + ")")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.sqlite"));
  ::close(fd);
  EXPECT_EQ(run_poltrack("run c.yaml --out out", dir.path()).status, 0);
  EXPECT_FALSE(fs::exists(dir / "out" / ".poltrack.lock"));  // the run removes its lock when it ends
}

TEST(HostileFolder, TemporaryFilesOfAKilledRunAreRemoved) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  ASSERT_EQ(run_poltrack("run c.yaml --out out", dir.path()).status, 0);
  const fs::path trace_dir = dir / "out" / "traces" / "0-default" / "hybrid[oracle]";
  write_text(dir / "out" / ".summary.csv.poltrack-tmp-99999-0", "half");
  write_text(trace_dir / ".trial_0.csv.poltrack-tmp-99999-1", "half");
  fs::create_directories(dir / "out" / "figures" / ".render.poltrack-tmp-99999-2");
  write_text(dir / "out" / "figures" / ".render.poltrack-tmp-99999-2" / "sphere-x.png", "half");
  write_text(dir / "out" / "summary.csv.tmp", "not poltrack's name: kept");
  ASSERT_EQ(run_poltrack("run c.yaml --out out", dir.path()).status, 0);
  for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
    EXPECT_FALSE(contains(e.path().string(), "poltrack-tmp")) << e.path();
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.csv.tmp"));
}

// --- damaged stores -------------------------------------------------------------------

class HostileStore : public ::testing::Test {
 protected:
  void SetUp() override {
    write_text(dir_ / "c.yaml", kConfig);
    ASSERT_EQ(run_poltrack("run c.yaml --out out", dir_.path()).status, 0);
    good_ = read_text(dir_ / "out" / "trials.csv");
  }
  fs::path db() const { return dir_ / "out" / "results.sqlite"; }
  // The damaged store is refused with `why`, repaired, and the rerun comes out as before.
  void expect_refused_then_repaired(const std::string& why) {
    const std::string exports = read_text(dir_ / "out" / "trials.csv");
    const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir_.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(contains(r.err, "results.sqlite: the store is damaged")) << r.err;
    EXPECT_TRUE(contains(r.err, why)) << r.err;
    EXPECT_TRUE(contains(r.err, "poltrack repair")) << r.err;
    EXPECT_EQ(read_text(dir_ / "out" / "trials.csv"), exports);  // nothing rewritten from a damaged store
    const poltrack::test::Run fix = run_poltrack("repair out", dir_.path());
    EXPECT_EQ(fix.status, 0) << fix.err;
    EXPECT_TRUE(contains(fix.out, "dropped")) << fix.out;
    EXPECT_TRUE(contains(run_poltrack("repair out", dir_.path()).out, "passes its checks"));
    ASSERT_EQ(run_poltrack("run c.yaml --out out", dir_.path()).status, 0);
    EXPECT_EQ(read_text(dir_ / "out" / "trials.csv"), good_);
  }
  TempDir dir_;
  std::string good_;
};

TEST_F(HostileStore, AChangedValueIsFound) {
  sql(db(), "UPDATE trials SET chord_mean = chord_mean * 1.01 WHERE strategy = 1 AND trial = 2");
  expect_refused_then_repaired("point 0, strategy 1, trial 2");
}

TEST_F(HostileStore, AChangedPropertyIsFound) {
  sql(db(), "INSERT INTO trial_properties VALUES(0, 0, 1, 'drift_extra', 1.0)");
  expect_refused_then_repaired("point 0, strategy 0, trial 1");
}

TEST_F(HostileStore, ADeletedTrialWhoseHistogramsStayedIsFound) {
  sql(db(), "DELETE FROM trials WHERE strategy = 0 AND trial = 1");
  expect_refused_then_repaired("merged histograms of 1 (point, strategy)");
}

TEST_F(HostileStore, AChangedHistogramIsFound) {
  sql(db(), "UPDATE histograms SET counts = zeroblob(length(counts)) WHERE kind = 'track_chord' AND strategy = 1");
  expect_refused_then_repaired("point 0, strategy 1");
}

TEST_F(HostileStore, OverwrittenPagesAreFoundAndOnlyForceHelps) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db().c_str(), &h), SQLITE_OK);
  sqlite3_close(h);  // the last close checkpoints the journal into the file
  const auto size = fs::file_size(db());
  ASSERT_GE(size, 3 * 4096u);
  overwrite(db(), 4096, 4096, '\xA5');
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir_.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, "results.sqlite")) << r.err;
  EXPECT_TRUE(contains(r.err, "damaged")) << r.err;
  EXPECT_TRUE(contains(r.err, "--force")) << r.err;
  EXPECT_NE(run_poltrack("repair out", dir_.path()).status, 0);
  ASSERT_EQ(run_poltrack("run c.yaml --out out --force", dir_.path()).status, 0);
  EXPECT_EQ(read_text(dir_ / "out" / "trials.csv"), good_);
}

// A changed description of what was run (a strategy's label here) cannot be put back
// from the trials: refused, not repairable, and --force starts afresh.
TEST_F(HostileStore, AChangedHeaderIsRefusedAndOnlyForceHelps) {
  sql(db(), "UPDATE strategies SET label = label || 'x' WHERE strategy = 1");
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir_.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, "results.sqlite: the store is damaged: its header")) << r.err;
  EXPECT_TRUE(contains(r.err, "start afresh with --force")) << r.err;
  const poltrack::test::Run fix = run_poltrack("repair out", dir_.path());
  EXPECT_EQ(fix.status, 2) << fix.err;
  EXPECT_TRUE(contains(fix.err, "no repair can restore")) << fix.err;
  ASSERT_EQ(run_poltrack("run c.yaml --out out --force", dir_.path()).status, 0);
  EXPECT_EQ(read_text(dir_ / "out" / "trials.csv"), good_);
}

TEST_F(HostileStore, AnOverwrittenHeaderIsADamagedStore) {
  overwrite(db(), 0, 32, 'g');
  const poltrack::test::Run r = run_poltrack("run c.yaml --out out", dir_.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, "results.sqlite: the store is damaged")) << r.err;
}

// --- render -----------------------------------------------------------------------

TEST(HostileRender, ABadTraceIsNamedAndNothingIsDrawnOrLost) {
  TempDir dir;
  write_text(dir / "c.yaml", kConfig);
  ASSERT_EQ(run_poltrack("run c.yaml --out out", dir.path()).status, 0);
  ASSERT_EQ(run_poltrack("render out --size 64", dir.path()).status, 0);
  const auto figures = snapshot(dir / "out" / "figures");
  const fs::path trace = dir / "out" / "traces" / "0-default" / "hybrid-measured" / "trial_1.csv";
  for (const std::string bad : {"nan", "1e300", "-inf"}) {
    std::string text = read_text(trace);
    const auto line3 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1) + 1;  // the 4th line
    const auto field = text.find(',', text.find(',', line3) + 1) + 1;                  // its s_in1
    text.replace(field, text.find(',', field) - field, bad);
    write_text(trace, text);
    const poltrack::test::Run r = run_poltrack("render out --size 64", dir.path());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(contains(r.err, trace.lexically_relative(dir.path()).string() + ":4:")) << r.err;
    EXPECT_EQ(snapshot(dir / "out" / "figures"), figures) << bad;
    ASSERT_EQ(run_poltrack("run c.yaml --out out --force", dir.path()).status, 0);  // a fresh trace
    ASSERT_EQ(run_poltrack("render out --size 64", dir.path()).status, 0);
  }
}

TEST(HostileOutput, AFullStandardOutputIsAnError) {
  TempDir dir;
  const std::string cmd = "'" POLTRACK_BINARY "' list >/dev/full 2>'" + (dir / "err").string() + "'";
  const int raw = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) != 0) << raw;
  EXPECT_TRUE(contains(read_text(dir / "err"), "cannot write to standard output")) << read_text(dir / "err");
}
