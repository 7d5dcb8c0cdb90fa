#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace edwards::sqlite {

// An SQLite failure; the message names the database file and, for statements, the SQL.
class Error : public std::runtime_error {
 public:
  Error(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }  // extended result code, e.g. SQLITE_CONSTRAINT_PRIMARYKEY

 private:
  int code_;
};

// A prepared statement (owns the sqlite3_stmt). Bind indices count from 1, columns from 0, as
// in the C API. Move-only.
class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // A non-finite double binds NULL: SQLite would store NaN as NULL anyway and infinity is
  // never written (docs/running.md).
  Statement& bind_double(int index, double value);
  Statement& bind_int64(int index, std::int64_t value);
  Statement& bind_text(int index, std::string_view text);
  Statement& bind_blob(int index, std::string_view bytes);
  Statement& bind_null(int index);

  // Steps once: true if a row is available, false when the statement is done.
  bool step();
  // Steps to the end (for statements without result rows), then resets.
  void run();
  // Resets and clears the bindings, ready to run again.
  void reset();

  bool is_null(int column) const;
  double column_double(int column) const;  // NaN for NULL
  std::int64_t column_int64(int column) const;
  std::string column_text(int column) const;
  std::string column_blob(int column) const;

  sqlite3_stmt* get() const { return stmt_; }

 private:
  [[noreturn]] void fail(int code, const char* what) const;
  void check_bind(int code, int index) const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

// An open database connection (owns the sqlite3*). Move-only.
class Database {
 public:
  // `flags` as for sqlite3_open_v2, e.g. SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE.
  Database(const std::string& path, int flags);
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Runs one or more statements without results (schema, pragmas).
  void exec(const std::string& sql);
  Statement prepare(std::string_view sql) const { return Statement(db_, sql); }
  // The integer value of `PRAGMA name` (application_id, user_version), 0 when it has none.
  std::int64_t pragma_int(std::string_view name) const;
  // Rows changed by the last INSERT, UPDATE or DELETE.
  std::int64_t changes() const { return sqlite3_changes64(db_); }

  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back if destroyed before commit() (an exception).
// IMMEDIATE takes the write lock at the start, so a busy database fails here, not mid-way.
class Transaction {
 public:
  explicit Transaction(Database& db);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Database* db_;
  bool open_ = true;
};

}  // namespace edwards::sqlite
