#include "storage/sqlite.h"

#include <cmath>
#include <limits>
#include <utility>

namespace edwards::sqlite {
namespace {

std::string file_of(sqlite3* db) {
  const char* name = db != nullptr ? sqlite3_db_filename(db, "main") : nullptr;
  return name != nullptr && *name != '\0' ? name : "(in-memory database)";
}

}  // namespace

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  const int code =
      sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (code != SQLITE_OK) {
    throw Error(code, "SQLite error in " + file_of(db) + ": " + sqlite3_errmsg(db) +
                          " (preparing `" + std::string(sql) + "`)");
  }
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::fail(int code, const char* what) const {
  const char* sql = stmt_ != nullptr ? sqlite3_sql(stmt_) : nullptr;
  throw Error(code, "SQLite error in " + file_of(db_) + ": " + sqlite3_errmsg(db_) + " (" + what +
                        " `" + (sql != nullptr ? sql : "") + "`)");
}

void Statement::check_bind(int code, int index) const {
  if (code != SQLITE_OK) {
    fail(code, ("binding parameter " + std::to_string(index) + " of").c_str());
  }
}

Statement& Statement::bind_double(int index, double value) {
  check_bind(std::isfinite(value) ? sqlite3_bind_double(stmt_, index, value)
                                  : sqlite3_bind_null(stmt_, index),
             index);
  return *this;
}

Statement& Statement::bind_int64(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind_text(int index, std::string_view text) {
  check_bind(
      sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      index);
  return *this;
}

Statement& Statement::bind_blob(int index, std::string_view bytes) {
  // A non-null pointer even for an empty blob, so that it is stored as a zero-length BLOB and
  // not as NULL.
  static const char kEmpty = 0;
  check_bind(sqlite3_bind_blob64(stmt_, index, bytes.empty() ? &kEmpty : bytes.data(), bytes.size(),
                                 SQLITE_TRANSIENT),
             index);
  return *this;
}

Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

bool Statement::step() {
  const int code = sqlite3_step(stmt_);
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  // Reset here so that the statement can be reused after, e.g., a constraint failure.
  const int extended = sqlite3_extended_errcode(db_);
  std::string message = "SQLite error in " + file_of(db_) + ": " + sqlite3_errmsg(db_);
  const char* sql = sqlite3_sql(stmt_);
  message += " (running `" + std::string(sql != nullptr ? sql : "") + "`)";
  sqlite3_reset(stmt_);
  throw Error(extended != 0 ? extended : code, message);
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

double Statement::column_double(int column) const {
  return is_null(column) ? std::numeric_limits<double>::quiet_NaN()
                         : sqlite3_column_double(stmt_, column);
}

std::int64_t Statement::column_int64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

std::string Statement::column_text(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size));
}

std::string Statement::column_blob(int column) const {
  const void* blob = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (blob == nullptr) return {};
  return std::string(static_cast<const char*>(blob), static_cast<std::size_t>(size));
}

Database::Database(const std::string& path, int flags) : path_(path) {
  const int code = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_EXRESCODE, nullptr);
  if (code != SQLITE_OK) {
    const std::string message = "cannot open database " + path + ": " +
                                (db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(code));
    sqlite3_close_v2(db_);  // the handle is allocated even when opening fails
    db_ = nullptr;
    throw Error(code, message);
  }
}

Database::Database(Database&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    path_ = std::move(other.path_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

// close_v2 defers the close until the last statement is finalised, whatever the order of
// destruction of the owners.
Database::~Database() { sqlite3_close_v2(db_); }

std::int64_t Database::pragma_int(std::string_view name) const {
  Statement s = prepare(std::string("PRAGMA ") + std::string(name));
  return s.step() ? s.column_int64(0) : 0;
}

void Database::exec(const std::string& sql) {
  char* error = nullptr;
  const int code = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error);
  if (code != SQLITE_OK) {
    std::string message = "SQLite error in " + path_ + ": " +
                          (error != nullptr ? error : sqlite3_errstr(code)) + " (running `" + sql +
                          "`)";
    sqlite3_free(error);
    throw Error(sqlite3_extended_errcode(db_), message);
  }
}

Transaction::Transaction(Database& db) : db_(&db) { db.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (open_) {
    // Nothing to report from a destructor; SQLite rolls back by itself if even this fails.
    sqlite3_exec(db_->get(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::commit() {
  db_->exec("COMMIT");
  open_ = false;
}

}  // namespace edwards::sqlite
