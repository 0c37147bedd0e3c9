#include "server/sqlite_job_store.h"

#include <sqlite3.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "primesh/core/absl_compat.h"

namespace primesh::server {
namespace {

absl::Status SqlError(sqlite3* db, std::string_view what) {
  const int code = sqlite3_errcode(db);
  const std::string message = absl::StrCat("database: ", Absl(what), ": ", sqlite3_errmsg(db));
  if (code == SQLITE_FULL) return absl::ResourceExhaustedError(message);
  if (code == SQLITE_CONSTRAINT) return absl::AlreadyExistsError(message);
  return absl::UnavailableError(message);
}

// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  bool ok() const { return stmt_ != nullptr; }
  void Bind(int i, std::string_view text) {
    sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  }
  void BindNullable(int i, std::string_view text) {
    if (text.empty()) {
      sqlite3_bind_null(stmt_, i);
    } else {
      Bind(i, text);
    }
  }
  void BindBlob(int i, const std::string& blob) {
    sqlite3_bind_blob(stmt_, i, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
  }
  void Bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  int Step() { return sqlite3_step(stmt_); }
  std::string Blob(int column) {
    const void* data = sqlite3_column_blob(stmt_, column);
    return std::string(static_cast<const char*>(data), sqlite3_column_bytes(stmt_, column));
  }
  int64_t Int(int column) { return sqlite3_column_int64(stmt_, column); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

template <typename Message>
absl::StatusOr<Message> Parse(const std::string& blob, std::string_view what) {
  Message m;
  if (!m.ParseFromString(blob)) {
    return absl::DataLossError(absl::StrCat("database: a corrupt ", Absl(what), " record"));
  }
  return m;
}

std::string StateList(const std::vector<v1::Job::State>& states) {
  std::vector<std::string> numbers;
  for (v1::Job::State s : states) numbers.push_back(absl::StrCat(static_cast<int>(s)));
  return absl::StrJoin(numbers, ",");
}

}  // namespace

absl::StatusOr<std::unique_ptr<SqliteJobStore>> SqliteJobStore::Open(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    absl::Status s = absl::UnavailableError(
        absl::StrCat("cannot open the database ", path, ": ", sqlite3_errmsg(db)));
    sqlite3_close(db);
    return s;
  }
  std::unique_ptr<SqliteJobStore> store(new SqliteJobStore(db));
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never block the writer. synchronous=FULL: a commit is on disk when it returns,
  // so an acknowledged chunk's committed size survives a power loss, not only a kill -9.
  const char* schema = R"sql(
    PRAGMA journal_mode = WAL;
    PRAGMA synchronous = FULL;
    CREATE TABLE IF NOT EXISTS uploads (
      id TEXT PRIMARY KEY,
      request_id TEXT UNIQUE,
      data BLOB NOT NULL);
    CREATE TABLE IF NOT EXISTS jobs (
      seq INTEGER PRIMARY KEY AUTOINCREMENT,
      id TEXT NOT NULL UNIQUE,
      request_id TEXT UNIQUE,
      state INTEGER NOT NULL,
      data BLOB NOT NULL);
    CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs (state, seq);
  )sql";
  char* error = nullptr;
  if (sqlite3_exec(db, schema, nullptr, nullptr, &error) != SQLITE_OK) {
    absl::Status s = absl::UnavailableError(
        absl::StrCat("cannot create the schema in ", path, ": ", error ? error : "?"));
    sqlite3_free(error);
    return s;
  }
  return store;
}

SqliteJobStore::~SqliteJobStore() { sqlite3_close(db_); }

absl::Status SqliteJobStore::CreateUpload(std::string_view id, std::string_view request_id,
                                          const v1::Upload& upload) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "INSERT INTO uploads (id, request_id, data) VALUES (?, ?, ?)");
  if (!st.ok()) return SqlError(db_, "insert upload");
  st.Bind(1, id);
  st.BindNullable(2, request_id);
  st.BindBlob(3, upload.SerializeAsString());
  if (st.Step() != SQLITE_DONE) return SqlError(db_, "insert upload");
  return absl::OkStatus();
}

absl::StatusOr<v1::Upload> SqliteJobStore::GetUpload(std::string_view id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT data FROM uploads WHERE id = ?");
  if (!st.ok()) return SqlError(db_, "get upload");
  st.Bind(1, id);
  const int rc = st.Step();
  if (rc == SQLITE_DONE)
    return absl::NotFoundError(absl::StrCat("uploads/", Absl(id), " not found"));
  if (rc != SQLITE_ROW) return SqlError(db_, "get upload");
  return Parse<v1::Upload>(st.Blob(0), "upload");
}

absl::StatusOr<std::optional<v1::Upload>> SqliteJobStore::FindUploadByRequestId(
    std::string_view request_id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT data FROM uploads WHERE request_id = ?");
  if (!st.ok()) return SqlError(db_, "find upload");
  st.Bind(1, request_id);
  const int rc = st.Step();
  if (rc == SQLITE_DONE) return std::optional<v1::Upload>();
  if (rc != SQLITE_ROW) return SqlError(db_, "find upload");
  absl::StatusOr<v1::Upload> upload = Parse<v1::Upload>(st.Blob(0), "upload");
  if (!upload.ok()) return upload.status();
  return std::optional<v1::Upload>(*std::move(upload));
}

absl::Status SqliteJobStore::UpdateUpload(std::string_view id, const v1::Upload& upload) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "UPDATE uploads SET data = ? WHERE id = ?");
  if (!st.ok()) return SqlError(db_, "update upload");
  st.BindBlob(1, upload.SerializeAsString());
  st.Bind(2, id);
  if (st.Step() != SQLITE_DONE) return SqlError(db_, "update upload");
  return absl::OkStatus();
}

absl::Status SqliteJobStore::CreateJob(std::string_view id, const v1::Job& job) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "INSERT INTO jobs (id, request_id, state, data) VALUES (?, ?, ?, ?)");
  if (!st.ok()) return SqlError(db_, "insert job");
  st.Bind(1, id);
  st.BindNullable(2, job.request_id());
  st.Bind(3, static_cast<int64_t>(job.state()));
  st.BindBlob(4, job.SerializeAsString());
  if (st.Step() != SQLITE_DONE) return SqlError(db_, "insert job");
  return absl::OkStatus();
}

absl::StatusOr<v1::Job> SqliteJobStore::GetJob(std::string_view id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT data FROM jobs WHERE id = ?");
  if (!st.ok()) return SqlError(db_, "get job");
  st.Bind(1, id);
  const int rc = st.Step();
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("jobs/", Absl(id), " not found"));
  if (rc != SQLITE_ROW) return SqlError(db_, "get job");
  return Parse<v1::Job>(st.Blob(0), "job");
}

absl::StatusOr<std::optional<v1::Job>> SqliteJobStore::FindJobByRequestId(
    std::string_view request_id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT data FROM jobs WHERE request_id = ?");
  if (!st.ok()) return SqlError(db_, "find job");
  st.Bind(1, request_id);
  const int rc = st.Step();
  if (rc == SQLITE_DONE) return std::optional<v1::Job>();
  if (rc != SQLITE_ROW) return SqlError(db_, "find job");
  absl::StatusOr<v1::Job> job = Parse<v1::Job>(st.Blob(0), "job");
  if (!job.ok()) return job.status();
  return std::optional<v1::Job>(*std::move(job));
}

absl::Status SqliteJobStore::UpdateJob(std::string_view id, const v1::Job& job) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "UPDATE jobs SET state = ?, data = ? WHERE id = ?");
  if (!st.ok()) return SqlError(db_, "update job");
  st.Bind(1, static_cast<int64_t>(job.state()));
  st.BindBlob(2, job.SerializeAsString());
  st.Bind(3, id);
  if (st.Step() != SQLITE_DONE) return SqlError(db_, "update job");
  if (sqlite3_changes(db_) == 0)
    return absl::NotFoundError(absl::StrCat("jobs/", Absl(id), " not found"));
  return absl::OkStatus();
}

absl::Status SqliteJobStore::DeleteJob(std::string_view id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "DELETE FROM jobs WHERE id = ?");
  if (!st.ok()) return SqlError(db_, "delete job");
  st.Bind(1, id);
  if (st.Step() != SQLITE_DONE) return SqlError(db_, "delete job");
  return absl::OkStatus();
}

absl::StatusOr<JobPage> SqliteJobStore::ListJobs(const std::vector<v1::Job::State>& states,
                                                 int64_t before, int limit) {
  std::lock_guard lock(mutex_);
  // The state list holds only enum numbers, so building it into the SQL is safe.
  const std::string sql =
      absl::StrCat("SELECT seq, data FROM jobs WHERE seq < ?",
                   states.empty() ? "" : absl::StrCat(" AND state IN (", StateList(states), ")"),
                   " ORDER BY seq DESC LIMIT ?");
  Statement st(db_, sql.c_str());
  if (!st.ok()) return SqlError(db_, "list jobs");
  st.Bind(1, before > 0 ? before : INT64_MAX);
  st.Bind(2, static_cast<int64_t>(limit) + 1);  // one more tells whether a next page exists
  JobPage page;
  int64_t last_seq = 0;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    if (static_cast<int>(page.jobs.size()) == limit) {
      page.next_before = last_seq;
      break;
    }
    last_seq = st.Int(0);
    absl::StatusOr<v1::Job> job = Parse<v1::Job>(st.Blob(1), "job");
    if (!job.ok()) return job.status();
    page.jobs.push_back(*std::move(job));
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) return SqlError(db_, "list jobs");
  return page;
}

absl::StatusOr<std::vector<v1::Job>> SqliteJobStore::JobsInStates(
    const std::vector<v1::Job::State>& states) {
  std::lock_guard lock(mutex_);
  const std::string sql = absl::StrCat("SELECT data FROM jobs WHERE state IN (", StateList(states),
                                       ") ORDER BY seq ASC");
  Statement st(db_, sql.c_str());
  if (!st.ok()) return SqlError(db_, "jobs in states");
  std::vector<v1::Job> jobs;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    absl::StatusOr<v1::Job> job = Parse<v1::Job>(st.Blob(0), "job");
    if (!job.ok()) return job.status();
    jobs.push_back(*std::move(job));
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "jobs in states");
  return jobs;
}

absl::StatusOr<std::map<v1::Job::State, int64_t>> SqliteJobStore::CountJobsByState() {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  if (!st.ok()) return SqlError(db_, "count jobs");
  std::map<v1::Job::State, int64_t> counts;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    counts[static_cast<v1::Job::State>(st.Int(0))] = st.Int(1);
  }
  if (rc != SQLITE_DONE) return SqlError(db_, "count jobs");
  return counts;
}

}  // namespace primesh::server
