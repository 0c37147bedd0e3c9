// The core of the service, free of gRPC (TensorFlow Serving's ServerCore in spirit): uploads,
// the bounded job queue and its worker pool, watchers, recovery after a restart. The gRPC
// handlers (reconstruction_service.cc) only translate to and from these calls.
//
// Every public call returns at once: its work runs on the manager's database pool (records) or
// disk pool (chunks, artifacts), and `done` is called there. Reconstructions run on the workers.
//
//   PRIMESH_ASSIGN_OR_RETURN(auto manager, JobManager::Create(options, std::move(jobs),
//                                                             std::move(blobs), &metrics));
//   manager->CreateJob(request, [](absl::StatusOr<v1::Job> job) { … });
//   …
//   manager->Shutdown();  // running jobs go back to the queue, to run after a restart
#ifndef PRIMESH_SERVER_JOB_MANAGER_H_
#define PRIMESH_SERVER_JOB_MANAGER_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "primesh/v1/reconstruction_service.pb.h"
#include "primesh/v1/resources.pb.h"
#include "server/blob_store.h"
#include "server/job_store.h"
#include "server/metrics.h"
#include "server/thread_pool.h"

namespace primesh {
class RunContext;
}

namespace primesh::server {

struct JobManagerOptions {
  // Jobs that run at once.
  int workers = 1;
  // Threads of one job; 0 = the machine's hardware threads divided by `workers` (at least 1).
  int threads_per_job = 0;
  // Jobs that may wait for a worker; one more is kResourceExhausted.
  int max_queued = 16;
  // Largest upload accepted, bytes.
  int64_t max_upload_bytes = int64_t{8} << 30;
  // Most points a job's cloud may have (kResourceExhausted beyond: the job fails).
  uint64_t max_points = 200'000'000;
  // A job interrupted by a crash this many times fails instead of running again.
  int max_attempts = 3;
  // A job running longer than this fails with DEADLINE_EXCEEDED; zero = no limit.
  absl::Duration job_timeout = absl::ZeroDuration();
  // The chunk size uploads use (and the largest chunk accepted), bytes.
  int chunk_size = 1 << 20;
  // For tests only: every job stays RUNNING this long before it reads its input (cancellable), so
  // that a test can cancel it or kill the server while it runs without racing a fast job.
  absl::Duration test_job_delay = absl::ZeroDuration();
};

template <typename T>
using Done = std::function<void(absl::StatusOr<T>)>;

// What ReadArtifact streams: resolved once, then read chunk by chunk.
struct ArtifactRef {
  std::string job_id;
  std::string file_name;
  int64_t size_bytes = 0;
  std::string sha256;
};

class JobManager {
 public:
  // Opens the manager over the stores and recovers: jobs that were running when the previous
  // process died are queued again (or fail after max_attempts), queued ones stay queued. Workers
  // start at once.
  static absl::StatusOr<std::unique_ptr<JobManager>> Create(const JobManagerOptions& options,
                                                            std::unique_ptr<JobStore> jobs,
                                                            std::unique_ptr<BlobStore> blobs,
                                                            Metrics* metrics);
  // Shuts down if Shutdown() was not called.
  ~JobManager();

  // Stops the workers: running jobs are cancelled and stored as QUEUED again (not counted as an
  // attempt), so that the next process runs them; new jobs are refused (kUnavailable). Other
  // calls keep working until the manager is destroyed. Idempotent.
  void Shutdown();

  void StartUpload(const v1::StartUploadRequest& request, Done<v1::Upload> done);
  // One chunk of upload `name`; `crc32c` is checked when set.
  void WriteUploadChunk(std::string name, int64_t write_offset, std::string data,
                        std::optional<uint32_t> crc32c, Done<v1::Upload> done);
  void QueryUpload(std::string name, Done<v1::Upload> done);

  void CreateJob(const v1::CreateJobRequest& request, Done<v1::Job> done);
  void GetJob(std::string name, Done<v1::Job> done);
  void ListJobs(const v1::ListJobsRequest& request, Done<v1::ListJobsResponse> done);
  void DeleteJob(std::string name, std::function<void(absl::Status)> done);
  void CancelJob(std::string name, Done<v1::Job> done);
  void GetJobResult(std::string name, Done<v1::JobResultView> done);

  void OpenArtifact(const v1::ReadArtifactRequest& request, Done<ArtifactRef> done);
  // Up to chunk_size bytes of the artifact from `offset` (empty at its end).
  void ReadArtifactChunk(const ArtifactRef& artifact, int64_t offset, Done<v1::ArtifactChunk> done);

  using Watcher = std::function<void(const v1::Job&)>;
  // Calls `watcher` with the job's snapshot and then on every change, until Unwatch(token); the
  // calls never overlap and come in order. When the job cannot be watched (kNotFound, a bad
  // name) `on_error` is called instead and the watcher never. The watcher must not block or call
  // the manager.
  // `*token` is set before the watcher can first be called (for an Unwatch from inside it).
  uint64_t Watch(std::string name, Watcher watcher, std::function<void(absl::Status)> on_error,
                 std::atomic<uint64_t>* token = nullptr);
  // After it returns the watcher is not running and will not be called again.
  void Unwatch(uint64_t token);

  int chunk_size() const { return options_.chunk_size; }

 private:
  struct ActiveJob {
    v1::Job job;                    // the live snapshot, progress included
    RunContext* context = nullptr;  // while a worker runs it
    bool cancel_requested = false;
    absl::Time started;
    absl::Time last_notified;
  };
  struct WatcherEntry {
    std::string job_id;
    Watcher watcher;
  };

  JobManager(const JobManagerOptions& options, std::unique_ptr<JobStore> jobs,
             std::unique_ptr<BlobStore> blobs, Metrics* metrics);
  absl::Status Recover();
  void WorkerLoop();
  void RunJob(const std::string& id);
  // The reconstruction itself: input to artifacts, filling `result`.
  absl::Status Execute(const v1::Job& job, RunContext& context, v1::JobResult& result);
  void OnProgress(const std::string& id, std::string_view stage, double fraction);
  // Stores `job` (its final or a new state) and tells the watchers. Logs the transition.
  void Transition(const std::string& id, const v1::Job& job, v1::Job::State from);
  void NotifyLocked(const std::string& id, const v1::Job& job);
  std::string NewId();
  std::shared_ptr<std::mutex> UploadMutex(const std::string& id);
  absl::StatusOr<v1::Upload> WriteChunkNow(const std::string& name, int64_t offset,
                                           const std::string& data, std::optional<uint32_t> crc);
  absl::StatusOr<v1::Job> CreateJobNow(const v1::CreateJobRequest& request);
  absl::StatusOr<v1::Job> CancelJobNow(const std::string& name);
  absl::StatusOr<v1::Job> GetJobNow(const std::string& id);
  void UpdateQueueMetricLocked();

  const JobManagerOptions options_;
  const int threads_per_job_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<BlobStore> blobs_;
  Metrics* metrics_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable queue_ready_;
  std::deque<std::string> queue_;
  int reserved_ = 0;  // queue places taken by CreateJob calls that are storing their job
  std::map<std::string, ActiveJob> active_;  // every QUEUED and RUNNING job
  std::map<uint64_t, WatcherEntry> watchers_;
  uint64_t next_token_ = 1;
  bool stopping_ = false;
  std::mt19937_64 random_;

  std::mutex create_mutex_;  // serialises the request_id check and the insert of CreateJob
  std::mutex uploads_mutex_;
  std::map<std::string, std::weak_ptr<std::mutex>> upload_mutexes_;

  // Declared last: destroyed (joined) first, while the state above still exists.
  std::unique_ptr<ThreadPool> db_pool_;
  std::unique_ptr<ThreadPool> disk_pool_;
  std::vector<std::thread> workers_;
};

// "uploads/ID" → ID, checking the collection and the id's characters; kInvalidArgument naming
// `field` otherwise.
absl::StatusOr<std::string> ParseName(std::string_view name, std::string_view collection,
                                      std::string_view field);

const char* JobStateName(v1::Job::State state);
bool IsTerminal(v1::Job::State state);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_JOB_MANAGER_H_
