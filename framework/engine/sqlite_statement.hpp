// A prepared SQLite statement, finalized on scope exit; errors are StoreErrors.
#pragma once

#include <fmt/format.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "framework/engine/store.hpp"

namespace poltrack {

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (const int rc = sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr); rc != SQLITE_OK)
      throw failure(db, rc, " (in: " + sql + ")");
  }
  // The error of result code `rc`, naming the store's file: damage and a held lock
  // are the user's to resolve (exit 2), anything else is internal.
  static StoreError failure(sqlite3* db, int rc, const std::string& context = {}) {
    const char* f = sqlite3_db_filename(db, "main");
    const std::string file = f && *f ? f : "results store";
    const int primary = rc & 0xFF;
    if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB)
      return StoreError(
          fmt::format("{}: the store is damaged ({}); start afresh with --force", file, sqlite3_errstr(rc)),
          ErrorCategory::failed_precondition);
    if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
      return StoreError(fmt::format("{}: another process holds the store ({})", file, sqlite3_errstr(rc)),
                        ErrorCategory::failed_precondition);
    return StoreError(fmt::format("{}: {}{}", file, sqlite3_errmsg(db), context));
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(st_, i, v);
    return *this;
  }
  Statement& bind(int i, double v) {
    if (std::isnan(v))
      sqlite3_bind_null(st_, i);
    else
      sqlite3_bind_double(st_, i, v);
    return *this;
  }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(st_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind_blob(int i, const void* p, std::size_t n) {
    sqlite3_bind_blob(st_, i, p, static_cast<int>(n), SQLITE_TRANSIENT);
    return *this;
  }
  // Steps once; true while a row is available.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw failure(db_, rc);
  }
  void run() {
    step();
    reset();
  }
  void reset() {
    sqlite3_reset(st_);
    sqlite3_clear_bindings(st_);
  }
  int columns() const { return sqlite3_column_count(st_); }
  std::string name(int c) const { return sqlite3_column_name(st_, c); }
  int type(int c) const { return sqlite3_column_type(st_, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(st_, c); }
  double real(int c) const {
    return sqlite3_column_type(st_, c) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                      : sqlite3_column_double(st_, c);
  }
  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(st_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  const void* blob(int c, std::size_t& n) const {
    n = static_cast<std::size_t>(sqlite3_column_bytes(st_, c));
    return sqlite3_column_blob(st_, c);
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
};

}  // namespace poltrack
