// The service's records: uploads and jobs, as their API messages. Behind an interface so that a
// shared database (PostgreSQL with `FOR UPDATE SKIP LOCKED` for the queue) can serve several
// replicas; the embedded default is SqliteJobStore (sqlite_job_store.h).
//
// Every method is thread-safe and may block (the caller runs it on a database pool). Ids are the
// part after "uploads/" or "jobs/". Every write is durable when it returns OK.
#ifndef PRIMESH_SERVER_JOB_STORE_H_
#define PRIMESH_SERVER_JOB_STORE_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/v1/resources.pb.h"

namespace primesh::server {

struct JobPage {
  std::vector<v1::Job> jobs;  // newest first
  int64_t next_before = 0;    // pass as `before` for the next page; 0 = no more
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // kAlreadyExists when `request_id` (non-empty) is taken.
  virtual absl::Status CreateUpload(std::string_view id, std::string_view request_id,
                                    const v1::Upload& upload) = 0;
  // kNotFound when absent.
  virtual absl::StatusOr<v1::Upload> GetUpload(std::string_view id) = 0;
  virtual absl::StatusOr<std::optional<v1::Upload>> FindUploadByRequestId(
      std::string_view request_id) = 0;
  virtual absl::Status UpdateUpload(std::string_view id, const v1::Upload& upload) = 0;

  virtual absl::Status CreateJob(std::string_view id, const v1::Job& job) = 0;
  virtual absl::StatusOr<v1::Job> GetJob(std::string_view id) = 0;
  virtual absl::StatusOr<std::optional<v1::Job>> FindJobByRequestId(
      std::string_view request_id) = 0;
  virtual absl::Status UpdateJob(std::string_view id, const v1::Job& job) = 0;
  virtual absl::Status DeleteJob(std::string_view id) = 0;
  // Jobs in any of `states` (every state when empty), newest first, older than position `before`
  // (0 = from the newest), at most `limit`.
  virtual absl::StatusOr<JobPage> ListJobs(const std::vector<v1::Job::State>& states,
                                           int64_t before, int limit) = 0;
  // Jobs in `states`, oldest first (for recovery after a restart).
  virtual absl::StatusOr<std::vector<v1::Job>> JobsInStates(
      const std::vector<v1::Job::State>& states) = 0;
  virtual absl::StatusOr<std::map<v1::Job::State, int64_t>> CountJobsByState() = 0;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_JOB_STORE_H_
