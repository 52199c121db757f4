#include "server/sqlite_db.hpp"

#include <sqlite3.h>

#include <algorithm>

namespace millkin::server {

namespace {
[[noreturn]] void fail(sqlite3* db, const std::string& what) {
  throw DatabaseError("sqlite " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}
}  // namespace

Statement::~Statement() {
  if (!in_use_) {
    sqlite3_finalize(stmt_);
    return;
  }
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  *in_use_ = false;
}

Statement& Statement::bind(int index, const std::string& text) {
  if (sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail(db_, "bind text");
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) fail(db_, "bind integer");
  return *this;
}

Statement& Statement::bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) fail(db_, "bind real");
  return *this;
}

Statement& Statement::bind(int index, const std::optional<std::string>& text_or_null) {
  if (text_or_null) return bind(index, *text_or_null);
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) fail(db_, "bind null");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, "step");
}

void Statement::run() {
  while (step()) {
  }
}

std::string Statement::text(int column) const {
  const auto* p = sqlite3_column_text(stmt_, column);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
           : std::string();
}

std::optional<std::string> Statement::optional_text(int column) const {
  if (sqlite3_column_type(stmt_, column) == SQLITE_NULL) return std::nullopt;
  return text(column);
}

std::int64_t Statement::integer(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::real(int column) const { return sqlite3_column_double(stmt_, column); }

Database::Database(const std::filesystem::path& file, Mode mode) {
  // NOMUTEX: every use is under mutex(), so SQLite's own per-call locking would only add cost.
  const int flags = (mode == Mode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(file.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw DatabaseError("cannot open job store " + file.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  if (mode == Mode::kReadOnly) return;  // journal mode and durability are the writer's (WAL is persistent)
  exec("PRAGMA journal_mode=WAL");
  // NORMAL in WAL mode survives a killed process (the case crash recovery covers); only power loss may
  // drop the last commits.
  exec("PRAGMA synchronous=NORMAL");
  exec("PRAGMA foreign_keys=ON");
}

Database::~Database() {
  for (auto& [sql, c] : statements_) sqlite3_finalize(c.stmt);
  sqlite3_close(db_);
}

Statement Database::prepare(const std::string& sql) {
  auto [it, added] = statements_.try_emplace(sql);
  Cached& c = it->second;
  if (c.in_use) {  // nested use of the same SQL: a one-off statement
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr) != SQLITE_OK)
      fail(db_, "prepare '" + sql + "'");
    return Statement(db_, stmt, nullptr);
  }
  if (!c.stmt && sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                                    &c.stmt, nullptr) != SQLITE_OK) {
    statements_.erase(it);
    fail(db_, "prepare '" + sql + "'");
  }
  c.in_use = true;
  return Statement(db_, c.stmt, &c.in_use);
}

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw DatabaseError("sqlite exec '" + sql + "': " + msg);
  }
}

int Database::changes() const { return sqlite3_changes(db_); }

ReaderPool::ReaderPool(const std::filesystem::path& file, std::size_t connections) {
  for (std::size_t i = 0; i < std::max<std::size_t>(connections, 1); ++i)
    readers_.push_back(std::make_unique<Database>(file, Database::Mode::kReadOnly));
}

Database& ReaderPool::acquire() {
  // Start at a different connection each time and take the first free one; wait only when all are busy.
  const std::size_t start = next_.fetch_add(1, std::memory_order_relaxed), n = readers_.size();
  for (std::size_t i = 0; i < n; ++i) {
    Database& db = *readers_[(start + i) % n];
    if (db.mutex().try_lock()) return db;
  }
  Database& db = *readers_[start % n];
  db.mutex().lock();
  return db;
}

WriteTransaction::WriteTransaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

WriteTransaction::~WriteTransaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK");
    } catch (...) {
    }
  }
}

void WriteTransaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace millkin::server
