// JobStore in one SQLite database (DIR/primesh.db) in WAL mode: no other process needed. Records
// are stored as their serialized API messages beside the columns that are queried.
#ifndef PRIMESH_SERVER_SQLITE_JOB_STORE_H_
#define PRIMESH_SERVER_SQLITE_JOB_STORE_H_

#include <memory>
#include <mutex>
#include <string>

#include "server/job_store.h"

struct sqlite3;

namespace primesh::server {

class SqliteJobStore final : public JobStore {
 public:
  // Opens or creates the database at `path` and its schema.
  static absl::StatusOr<std::unique_ptr<SqliteJobStore>> Open(const std::string& path);
  ~SqliteJobStore() override;

  absl::Status CreateUpload(std::string_view id, std::string_view request_id,
                            const v1::Upload& upload) override;
  absl::StatusOr<v1::Upload> GetUpload(std::string_view id) override;
  absl::StatusOr<std::optional<v1::Upload>> FindUploadByRequestId(
      std::string_view request_id) override;
  absl::Status UpdateUpload(std::string_view id, const v1::Upload& upload) override;

  absl::Status CreateJob(std::string_view id, const v1::Job& job) override;
  absl::StatusOr<v1::Job> GetJob(std::string_view id) override;
  absl::StatusOr<std::optional<v1::Job>> FindJobByRequestId(std::string_view request_id) override;
  absl::Status UpdateJob(std::string_view id, const v1::Job& job) override;
  absl::Status DeleteJob(std::string_view id) override;
  absl::StatusOr<JobPage> ListJobs(const std::vector<v1::Job::State>& states, int64_t before,
                                   int limit) override;
  absl::StatusOr<std::vector<v1::Job>> JobsInStates(
      const std::vector<v1::Job::State>& states) override;
  absl::StatusOr<std::map<v1::Job::State, int64_t>> CountJobsByState() override;

 private:
  explicit SqliteJobStore(sqlite3* db) : db_(db) {}

  std::mutex mutex_;  // one connection, used by one thread at a time
  sqlite3* db_;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_SQLITE_JOB_STORE_H_
