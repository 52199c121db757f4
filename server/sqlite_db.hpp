#pragma once
// A thin RAII layer over SQLite connections: prepared statements (cached per connection), transactions,
// errors as exceptions. A Database is one connection; callers hold Database::mutex() around every use.
// The job store has one read-write connection for every write and a few read-only ones (ReaderPool) so
// that status reads neither queue behind writers nor behind one another (WAL lets readers run beside a
// writer; each read sees every transaction committed before it began).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace millkin::server {

class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One use of a prepared statement. Cached statements (from Database::prepare) are reset and their
// bindings cleared when this ends, which also ends the read transaction a SELECT holds open; the
// statement stays compiled for the next call with the same SQL.
class Statement {
 public:
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds are 1-based, as in SQLite.
  Statement& bind(int index, const std::string& text);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, const std::optional<std::string>& text_or_null);
  // True while a row is available; false when the statement is done.
  bool step();
  void run();  // steps a statement that returns no rows

  std::string text(int column) const;  // "" for NULL
  std::optional<std::string> optional_text(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;

 private:
  friend class Database;
  // in_use: the cache's busy flag for this statement (nullptr: an uncached statement, finalized at the end).
  Statement(sqlite3* db, sqlite3_stmt* stmt, bool* in_use) : db_(db), stmt_(stmt), in_use_(in_use) {}

  sqlite3* db_;
  sqlite3_stmt* stmt_;
  bool* in_use_;
};

class Database {
 public:
  enum class Mode { kReadWrite, kReadOnly };
  // kReadWrite opens (creating) the file in WAL mode with a busy timeout; kReadOnly opens an existing
  // database that a read-write connection has already put in WAL mode.
  explicit Database(const std::filesystem::path& file, Mode mode = Mode::kReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);
  // Compiles `sql` on its first use on this connection and reuses it after (a status read spent most of
  // its store time in sqlite3_prepare_v2 and sqlite3_finalize before). A statement still in use (the same
  // SQL nested inside its own use) gets a fresh, uncached one.
  Statement prepare(const std::string& sql);
  int changes() const;
  std::mutex& mutex() { return mutex_; }

 private:
  struct Cached {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };
  sqlite3* db_ = nullptr;
  std::mutex mutex_;
  std::unordered_map<std::string, Cached> statements_;
};

// A few read-only connections to one database, each behind its own mutex. with() runs a read on a free
// one (waiting for one only when all are busy).
class ReaderPool {
 public:
  ReaderPool(const std::filesystem::path& file, std::size_t connections);

  template <class Read>
  auto with(Read&& read) {
    Database& db = acquire();
    std::lock_guard lock(db.mutex(), std::adopt_lock);
    return read(db);
  }

 private:
  Database& acquire();  // returns a connection with its mutex locked

  std::vector<std::unique_ptr<Database>> readers_;
  std::atomic<std::size_t> next_{0};
};

// BEGIN IMMEDIATE on construction (takes the write lock up front, so a writer never deadlocks on upgrade);
// rolls back unless commit() was called.
class WriteTransaction {
 public:
  explicit WriteTransaction(Database& db);
  ~WriteTransaction();
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace millkin::server
