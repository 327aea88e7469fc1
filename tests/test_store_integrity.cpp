// Every value a results store holds is under a check (framework/engine/store_integrity,
// docs/design.md §7): each column of each table, changed in one row, makes the reopened
// store refused — by a checksum, or by the header checks that come first (identity,
// schema, build, shard) — and the store as written opens.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/store.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace poltrack;
using namespace poltrack::test;

namespace {

struct Db {
  sqlite3* h = nullptr;
  explicit Db(const fs::path& file) { EXPECT_EQ(sqlite3_open(file.c_str(), &h), SQLITE_OK); }
  ~Db() { sqlite3_close(h); }
  std::vector<std::string> strings(const std::string& sql) const {
    std::vector<std::string> out;
    sqlite3_stmt* q = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(h, sql.c_str(), -1, &q, nullptr), SQLITE_OK) << sql;
    while (sqlite3_step(q) == SQLITE_ROW) {
      const unsigned char* t = sqlite3_column_text(q, 0);
      out.emplace_back(t ? reinterpret_cast<const char*>(t) : "");
    }
    sqlite3_finalize(q);
    return out;
  }
};

// Changes the value of `column` in the first row of `table` to another of its type.
void change_one_value(const fs::path& file, const std::string& table, const std::string& column) {
  Db db(file);
  const std::string row = "(SELECT min(rowid) FROM " + table + ")";
  const std::string type = db.strings("SELECT typeof(" + column + ") FROM " + table + " WHERE rowid = " + row)[0];
  std::string set;
  if (type == "integer")  // far enough that a key does not meet another row's
    set = column + " + 1000";
  else if (type == "real")
    set = column + " * 1.01 + 0.001";
  else if (type == "text")
    set = column + " || 'x'";
  else if (type == "blob")  // one count of the first bin, changed
    set = "CASE WHEN substr(" + column + ", 1, 1) = x'00' THEN x'01' ELSE x'00' END || substr(" + column + ", 2)";
  else
    set = "0.5";  // NULL
  char* err = nullptr;
  const std::string sql = "UPDATE " + table + " SET " + column + " = " + set + " WHERE rowid = " + row;
  ASSERT_EQ(sqlite3_exec(db.h, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << sql << ": " << (err ? err : "");
  ASSERT_EQ(sqlite3_changes(db.h), 1) << sql;
}

void copy_store(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  for (const char* suffix : {"", "-wal", "-shm"})
    if (fs::exists(from.string() + suffix))
      fs::copy_file(from.string() + suffix, (to / "results.sqlite").string() + suffix);
}

}  // namespace

TEST(StoreIntegrity, EverySingleChangedValueOfEveryTableIsFoundOnReopening) {
  TempDir dir;
  const std::string text = small_config(3, 60);
  write_text(dir / "c.yaml", text);
  ASSERT_EQ(run_poltrack("run c.yaml --out out --quiet", dir.path()).status, 0);
  const fs::path store = dir / "out" / "results.sqlite";
  {
    Db db(store);  // the last connection to close checkpoints the journal into the file
  }
  const ExperimentConfig cfg = parse_experiment(text, (dir / "c.yaml").string(), make_registry());
  {
    const fs::path as_written = dir / "as_written";
    copy_store(store, as_written);
    EXPECT_NO_THROW(ResultStore(as_written, cfg, false));
  }
  const std::vector<std::string> tables =
      Db(store).strings("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  ASSERT_EQ(tables.size(), 6u);
  int n = 0;
  for (const std::string& table : tables) {
    ASSERT_FALSE(Db(store).strings("SELECT 1 FROM " + table + " LIMIT 1").empty()) << table << " has rows";
    for (const std::string& column : Db(store).strings("SELECT name FROM pragma_table_info('" + table + "')")) {
      const fs::path copy = dir / ("changed_" + std::to_string(++n));
      copy_store(store, copy);
      change_one_value(copy / "results.sqlite", table, column);
      ASSERT_FALSE(HasFatalFailure()) << table << "." << column;
      EXPECT_THROW(ResultStore(copy, cfg, false), StoreError) << table << "." << column << " changed unnoticed";
      fs::remove_all(copy);
    }
  }
  EXPECT_GT(n, 100) << "every metric's column is one";
}
