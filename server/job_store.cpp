#include "server/job_store.hpp"

#include <variant>

#include "server/clock.hpp"

namespace millkin::server {

bool status::is_known(const std::string& s) {
  return s == kAccepted || s == kRunning || s == kSuccessful || s == kFailed || s == kDismissed;
}

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  process TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('accepted','running','successful','failed','dismissed')),
  progress INTEGER NOT NULL DEFAULT 0 CHECK (progress BETWEEN 0 AND 100),
  message TEXT NOT NULL DEFAULT '',
  spec TEXT NOT NULL,
  input_hash TEXT NOT NULL,
  engine_version TEXT NOT NULL,
  created TEXT NOT NULL,
  started TEXT,
  finished TEXT,
  updated TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  summary TEXT,
  arrays TEXT,
  result_path TEXT,
  result_checksum TEXT,
  reused_from TEXT,
  slurm_job_id TEXT
);
CREATE INDEX IF NOT EXISTS jobs_by_status ON jobs (status, seq);
CREATE INDEX IF NOT EXISTS jobs_by_input ON jobs (input_hash);
CREATE TABLE IF NOT EXISTS idempotency_keys (
  key TEXT PRIMARY KEY,
  body_hash TEXT NOT NULL,
  job_id TEXT,
  created TEXT NOT NULL
);
)sql";

constexpr const char* kColumns =
    "seq, id, process, status, progress, message, spec, input_hash, engine_version, created, started, "
    "finished, updated, attempts, summary, arrays, result_path, result_checksum, reused_from, slurm_job_id";

JobRecord read_job(const Statement& s) {
  JobRecord j;
  j.seq = s.integer(0);
  j.id = s.text(1);
  j.process = s.text(2);
  j.status = s.text(3);
  j.progress = static_cast<int>(s.integer(4));
  j.message = s.text(5);
  j.spec = s.text(6);
  j.input_hash = s.text(7);
  j.engine_version = s.text(8);
  j.created = s.text(9);
  j.started = s.optional_text(10);
  j.finished = s.optional_text(11);
  j.updated = s.text(12);
  j.attempts = static_cast<int>(s.integer(13));
  j.summary = s.optional_text(14);
  j.arrays = s.optional_text(15);
  j.result_path = s.optional_text(16);
  j.result_checksum = s.optional_text(17);
  j.reused_from = s.optional_text(18);
  j.slurm_job_id = s.optional_text(19);
  return j;
}

// Databases made before a column existed get it (NULL in every old row); CREATE TABLE IF NOT EXISTS
// leaves an existing table as it was.
void add_column_if_missing(Database& db, const std::string& column, const std::string& type) {
  auto s = db.prepare("SELECT 1 FROM pragma_table_info('jobs') WHERE name = ?");
  s.bind(1, column);
  if (!s.step()) db.exec("ALTER TABLE jobs ADD COLUMN " + column + " " + type);
}

// Creates or updates the schema through the write connection; returns `file` for the readers to open.
const std::filesystem::path& with_schema(Database& db, const std::filesystem::path& file) {
  std::lock_guard lock(db.mutex());
  WriteTransaction tx(db);
  db.exec(kSchema);
  add_column_if_missing(db, "slurm_job_id", "TEXT");
  tx.commit();
  return file;
}

// Read-only connections for status reads and listings: more than the two cores, so that a reader
// descheduled while it holds one does not stall the others.
constexpr std::size_t kReadConnections = 4;

}  // namespace

JobStore::JobStore(const std::filesystem::path& db_file)
    : db_(db_file), readers_(with_schema(db_, db_file), kReadConnections) {}

void JobStore::insert(const JobRecord& j, const std::string& idempotency_key) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  auto s = db_.prepare(
      "INSERT INTO jobs (id, process, status, progress, message, spec, input_hash, engine_version, created, "
      "started, finished, updated, attempts, summary, arrays, result_path, result_checksum, reused_from) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  s.bind(1, j.id).bind(2, j.process).bind(3, j.status).bind(4, std::int64_t{j.progress}).bind(5, j.message);
  s.bind(6, j.spec).bind(7, j.input_hash).bind(8, j.engine_version).bind(9, j.created).bind(10, j.started);
  s.bind(11, j.finished).bind(12, j.updated).bind(13, std::int64_t{j.attempts}).bind(14, j.summary);
  s.bind(15, j.arrays).bind(16, j.result_path).bind(17, j.result_checksum).bind(18, j.reused_from);
  s.run();
  if (!idempotency_key.empty()) {
    auto k = db_.prepare("UPDATE idempotency_keys SET job_id = ? WHERE key = ?");
    k.bind(1, j.id).bind(2, idempotency_key).run();
  }
  tx.commit();
}

std::optional<JobRecord> JobStore::get(const std::string& id) {
  static const std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?";
  return readers_.with([&](Database& db) -> std::optional<JobRecord> {
    auto s = db.prepare(sql);
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_job(s);
  });
}

std::vector<JobRecord> JobStore::list(const JobFilter& f) {
  static const std::string sql =
      std::string("SELECT ") + kColumns +
      " FROM jobs WHERE seq > ?1 AND (?2 IS NULL OR status = ?2) AND (?3 IS NULL OR process = ?3) ORDER BY seq LIMIT ?4";
  return readers_.with([&](Database& db) {
    auto s = db.prepare(sql);
    s.bind(1, f.after_seq).bind(2, f.status).bind(3, f.process).bind(4, std::int64_t{f.limit});
    std::vector<JobRecord> out;
    while (s.step()) out.push_back(read_job(s));
    return out;
  });
}

std::map<std::string, long> JobStore::count_by_status() {
  return readers_.with([](Database& db) {
    auto s = db.prepare("SELECT status, COUNT(*) FROM jobs GROUP BY status");
    std::map<std::string, long> out;
    while (s.step()) out[s.text(0)] = static_cast<long>(s.integer(1));
    return out;
  });
}

bool JobStore::transition_locked(const std::string& id, const std::string& now, const std::string& set,
                                 const std::string& guard, const std::vector<SqlValue>& values) {
  // ?1 is the time of the change, ?2 the job id; the caller's values bind from ?3 on.
  std::string sql = "UPDATE jobs SET " + set + ", updated = ?1 WHERE id = ?2";
  if (!guard.empty()) sql += " AND " + guard;
  auto s = db_.prepare(sql);
  s.bind(1, now).bind(2, id);
  int index = 3;
  for (const auto& v : values) std::visit([&](const auto& x) { s.bind(index++, x); }, v);
  s.run();
  return db_.changes() == 1;
}

bool JobStore::transition(const std::string& id, const std::string& set, const std::string& guard,
                          const std::vector<SqlValue>& values) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  const bool changed = transition_locked(id, now_rfc3339(), set, guard, values);
  tx.commit();
  return changed;
}

bool JobStore::start(const std::string& id) {
  return transition(id, "status = 'running', started = ?1, progress = 0, attempts = attempts + 1",
                    "status = 'accepted'");
}

void JobStore::set_progress(const std::string& id, int percent, const std::string& message) {
  transition(id, "progress = ?3, message = ?4", "status = 'running'", {std::int64_t{percent}, message});
}

bool JobStore::finish_successful(const std::string& id, const std::string& summary, const std::string& arrays,
                                 const std::string& result_path, const std::string& checksum) {
  return transition(id,
                    "status = 'successful', progress = 100, message = 'done', finished = ?1, summary = ?3, "
                    "arrays = ?4, result_path = ?5, result_checksum = ?6",
                    "status = 'running'", {summary, arrays, result_path, checksum});
}

bool JobStore::finish_failed(const std::string& id, const std::string& reason) {
  return transition(id, "status = 'failed', message = ?3, finished = ?1", "status IN ('accepted', 'running')",
                    {reason});
}

void JobStore::finish_cancelled(const std::string& id) {
  transition(id, "message = 'cancelled while running', finished = ?1", "status = 'dismissed' AND finished IS NULL");
}

void JobStore::requeue(const std::string& id, const std::string& message) {
  transition(id, "status = 'accepted', progress = 0, message = ?3, started = NULL", "status = 'running'", {message});
}

std::optional<std::string> JobStore::dismiss(const std::string& id) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  auto q = db_.prepare("SELECT status FROM jobs WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  const std::string was = q.text(0);
  const std::string now = now_rfc3339();
  std::string message;
  std::optional<std::string> finished = now;
  if (was == status::kAccepted) {
    message = "cancelled before it started";
  } else if (was == status::kRunning) {
    message = "cancel requested; the engine stops at its next safe point";
    finished.reset();  // set by the worker once the engine has stopped
  } else if (was == status::kSuccessful || was == status::kFailed) {
    message = "dismissed by request (was " + was + ")";
  } else {
    return was;  // already dismissed: nothing changes
  }
  transition_locked(id, now, "status = 'dismissed', message = ?3, finished = COALESCE(finished, ?4)", "",
                    {message, finished});
  tx.commit();
  return was;
}

bool JobStore::result_path_in_use(const std::string& result_path, const std::string& except_id) {
  return readers_.with([&](Database& db) {
    auto s = db.prepare("SELECT 1 FROM jobs WHERE result_path = ?1 AND id != ?2 AND status = 'successful' LIMIT 1");
    s.bind(1, result_path).bind(2, except_id);
    return s.step();
  });
}

std::vector<std::pair<std::string, std::string>> JobStore::expire_finished_before(const std::string& cutoff,
                                                                                    const std::string& message) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  std::vector<std::pair<std::string, std::string>> expired;
  {
    auto q = db_.prepare(
        "SELECT id, COALESCE(result_path, '') FROM jobs WHERE status IN ('successful', 'failed') AND finished < ?1 "
        "ORDER BY seq");
    q.bind(1, cutoff);
    while (q.step()) expired.emplace_back(q.text(0), q.text(1));
  }
  const std::string now = now_rfc3339();
  for (const auto& [id, path] : expired)
    transition_locked(id, now, "status = 'dismissed', message = ?3", "status IN ('successful', 'failed')", {message});
  tx.commit();
  return expired;
}

std::optional<JobRecord> JobStore::find_reusable(const std::string& input_hash, const std::string& spec,
                                                 const std::string& engine_version) {
  // The hash narrows the search; comparing the spec text itself rules out a hash collision.
  static const std::string sql = std::string("SELECT ") + kColumns +
                                 " FROM jobs WHERE input_hash = ?1 AND spec = ?2 AND engine_version = ?3 AND "
                                 "status = 'successful' AND result_path IS NOT NULL ORDER BY seq LIMIT 1";
  return readers_.with([&](Database& db) -> std::optional<JobRecord> {
    auto s = db.prepare(sql);
    s.bind(1, input_hash).bind(2, spec).bind(3, engine_version);
    if (!s.step()) return std::nullopt;
    return read_job(s);
  });
}

RecoveryReport JobStore::recover(int max_attempts, bool keep_slurm_jobs) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  RecoveryReport report;
  const std::string now = now_rfc3339();
  if (keep_slurm_jobs) {
    auto s = db_.prepare(
        "SELECT id FROM jobs WHERE slurm_job_id IS NOT NULL AND (status IN ('accepted', 'running') OR "
        "(status = 'dismissed' AND finished IS NULL)) ORDER BY seq");
    while (s.step()) report.in_slurm.push_back(s.text(0));
  } else {
    db_.exec("UPDATE jobs SET slurm_job_id = NULL WHERE status IN ('accepted', 'running')");
  }
  // Below, "not in Slurm": in_slurm's jobs are left to the Slurm executor.
  const std::string here = keep_slurm_jobs ? " AND slurm_job_id IS NULL" : "";
  {
    auto s = db_.prepare("SELECT id, attempts FROM jobs WHERE status = 'running'" + here + " ORDER BY seq");
    std::vector<std::pair<std::string, int>> running;
    while (s.step()) running.emplace_back(s.text(0), static_cast<int>(s.integer(1)));
    for (const auto& [id, attempts] : running) {
      const bool again = attempts < max_attempts;
      const std::string message =
          again ? "the server stopped while this job was running (attempt " + std::to_string(attempts) +
                      "); queued to run again"
                : "the server stopped while this job was running, " + std::to_string(attempts) +
                      " attempt(s) of " + std::to_string(max_attempts) + " used; not retried";
      transition_locked(id, now,
                        again ? "status = 'accepted', progress = 0, started = NULL, message = ?3"
                              : "status = 'failed', message = ?3, finished = ?1",
                        "", {message});
      (again ? report.requeued : report.failed).push_back(id);
    }
  }
  // Keys claimed by a request the crash interrupted never got a job: free them.
  db_.exec("DELETE FROM idempotency_keys WHERE job_id IS NULL");
  // A job whose running task was cancelled but never acknowledged gets its finish time now.
  auto c = db_.prepare("UPDATE jobs SET finished = ?1, updated = ?1 WHERE status = 'dismissed' AND finished IS NULL" + here);
  c.bind(1, now).run();
  auto q = db_.prepare("SELECT id FROM jobs WHERE status = 'accepted'" + here + " ORDER BY seq");
  while (q.step()) report.queued.push_back(q.text(0));
  tx.commit();
  return report;
}

bool JobStore::set_slurm_job_id(const std::string& id, const std::string& slurm_job_id) {
  return transition(id, "slurm_job_id = ?3", "slurm_job_id IS NULL", {slurm_job_id});
}

KeyClaim JobStore::claim_key(const std::string& key, const std::string& body_hash) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  auto q = db_.prepare("SELECT body_hash, job_id FROM idempotency_keys WHERE key = ?");
  q.bind(1, key);
  if (q.step()) {
    if (q.text(0) != body_hash) return {KeyOutcome::kDifferentBody, {}};
    const auto job = q.optional_text(1);
    if (!job) return {KeyOutcome::kInProgress, {}};
    return {KeyOutcome::kReplay, *job};
  }
  auto i = db_.prepare("INSERT INTO idempotency_keys (key, body_hash, job_id, created) VALUES (?, ?, NULL, ?)");
  i.bind(1, key).bind(2, body_hash).bind(3, now_rfc3339()).run();
  tx.commit();
  return {KeyOutcome::kClaimed, {}};
}

void JobStore::release_key(const std::string& key) {
  std::lock_guard lock(db_.mutex());
  WriteTransaction tx(db_);
  auto s = db_.prepare("DELETE FROM idempotency_keys WHERE key = ? AND job_id IS NULL");
  s.bind(1, key).run();
  tx.commit();
}

}  // namespace millkin::server
