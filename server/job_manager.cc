#include "server/job_manager.h"

#include <algorithm>
#include <thread>

#include "absl/strings/cord.h"
#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/run_context.h"
#include "primesh/io/read.h"
#include "primesh/io/write_file.h"
#include "primesh/pipeline/artifacts.h"
#include "primesh/pipeline/reconstruct.h"
#include "server/crc32c.h"
#include "server/curves.h"
#include "server/log.h"
#include "server/options.h"
#include "server/sha256.h"

namespace primesh::server {
namespace {

// The files of each artifact kind, as `primesh reconstruct` names them. A job lists the kinds
// whose file it produced; the others are NOT_FOUND ("not produced by this server version").
struct KindFile {
  v1::ArtifactKind kind;
  std::string_view file;
};
constexpr KindFile kKindFiles[] = {
    {v1::MESH_DRACO, "mesh.drc"},
    {v1::MESH_GLB, "mesh.glb"},
    {v1::MESH_PLY, "mesh.ply"},
    {v1::CURVES, "curves.json"},
    {v1::PRIMITIVES, pipeline::kPrimitivesFile},
    {v1::LABELS, pipeline::kLabelsFile},
    {v1::REPORT, pipeline::kReportFile},
};

void SetTime(google::protobuf::Timestamp* t, absl::Time time) {
  const int64_t micros = absl::ToUnixMicros(time);
  t->set_seconds(micros / 1'000'000);
  t->set_nanos(static_cast<int32_t>(micros % 1'000'000) * 1000);
}

void SetDuration(google::protobuf::Duration* d, double seconds) {
  const int64_t nanos = static_cast<int64_t>(seconds * 1e9);
  d->set_seconds(nanos / 1'000'000'000);
  d->set_nanos(static_cast<int32_t>(nanos % 1'000'000'000));
}

std::string StatusCodeName(absl::StatusCode code) { return absl::StatusCodeToString(code); }

std::optional<io::Format> ToFormat(v1::Upload::Format f) {
  switch (f) {
    case v1::Upload::PLY:
      return io::Format::kPly;
    case v1::Upload::XYZ:
      return io::Format::kXyz;
    case v1::Upload::PTS:
      return io::Format::kPts;
    case v1::Upload::CSV:
      return io::Format::kCsv;
    case v1::Upload::PCD:
      return io::Format::kPcd;
    case v1::Upload::LAS:
      return io::Format::kLas;
    default:
      return std::nullopt;
  }
}

absl::Status WithPayload(absl::Status status, const google::protobuf::Message& detail) {
  status.SetPayload(absl::StrCat("type.googleapis.com/", detail.GetTypeName()),
                    absl::Cord(detail.SerializeAsString()));
  return status;
}

absl::StatusOr<std::vector<v1::Job::State>> ParseFilter(std::string_view filter) {
  std::vector<v1::Job::State> states;
  const std::string_view trimmed = Std(absl::StripAsciiWhitespace(Absl(filter)));
  if (trimmed.empty()) return states;
  for (absl::string_view term : absl::StrSplit(Absl(trimmed), " OR ")) {
    std::vector<absl::string_view> sides = absl::StrSplit(term, '=');
    v1::Job::State state;
    if (sides.size() != 2 || absl::StripAsciiWhitespace(sides[0]) != "state" ||
        !v1::Job::State_Parse(std::string(absl::StripAsciiWhitespace(sides[1])), &state) ||
        state == v1::Job::STATE_UNSPECIFIED) {
      return absl::InvalidArgumentError(absl::StrCat(
          "filter: '", term,
          "' is not `state = QUEUED|RUNNING|SUCCEEDED|FAILED|CANCELLED` (terms joined by OR)"));
    }
    states.push_back(state);
  }
  return states;
}

constexpr std::string_view kPageTokenPrefix = "jobs-before:";

}  // namespace

const char* JobStateName(v1::Job::State state) {
  switch (state) {
    case v1::Job::QUEUED:
      return "QUEUED";
    case v1::Job::RUNNING:
      return "RUNNING";
    case v1::Job::SUCCEEDED:
      return "SUCCEEDED";
    case v1::Job::FAILED:
      return "FAILED";
    case v1::Job::CANCELLED:
      return "CANCELLED";
    default:
      return "STATE_UNSPECIFIED";
  }
}

bool IsTerminal(v1::Job::State state) {
  return state == v1::Job::SUCCEEDED || state == v1::Job::FAILED || state == v1::Job::CANCELLED;
}

absl::StatusOr<std::string> ParseName(std::string_view name, std::string_view collection,
                                      std::string_view field) {
  const std::string prefix = absl::StrCat(Absl(collection), "/");
  std::string_view id = name;
  const bool ok_prefix = id.starts_with(prefix);
  if (ok_prefix) id.remove_prefix(prefix.size());
  bool ok = ok_prefix && !id.empty() && id.size() <= 64;
  for (char c : id) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) ok = false;
  }
  if (!ok) {
    return absl::InvalidArgumentError(absl::StrCat(Absl(field), ": expected '", prefix,
                                                   "{id}', got '", Absl(name.substr(0, 100)), "'"));
  }
  return std::string(id);
}

JobManager::JobManager(const JobManagerOptions& options, std::unique_ptr<JobStore> jobs,
                       std::unique_ptr<BlobStore> blobs, Metrics* metrics)
    : options_(options),
      threads_per_job_(options.threads_per_job > 0
                           ? options.threads_per_job
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) /
                                             std::max(1, options.workers))),
      store_(std::move(jobs)),
      blobs_(std::move(blobs)),
      metrics_(metrics),
      random_(std::random_device{}()) {}

absl::StatusOr<std::unique_ptr<JobManager>> JobManager::Create(const JobManagerOptions& options,
                                                               std::unique_ptr<JobStore> jobs,
                                                               std::unique_ptr<BlobStore> blobs,
                                                               Metrics* metrics) {
  if (options.workers < 1) return absl::InvalidArgumentError("--workers: expected at least 1");
  if (options.max_queued < 0) return absl::InvalidArgumentError("--max-queued: expected >= 0");
  if (options.max_attempts < 1) {
    return absl::InvalidArgumentError("--max-attempts: expected at least 1");
  }
  std::unique_ptr<JobManager> manager(
      new JobManager(options, std::move(jobs), std::move(blobs), metrics));
  if (absl::Status s = manager->Recover(); !s.ok()) return s;
  manager->db_pool_ = std::make_unique<ThreadPool>("primesh-db", 2);
  manager->disk_pool_ = std::make_unique<ThreadPool>("primesh-disk", 2);
  for (int i = 0; i < options.workers; ++i) {
    manager->workers_.emplace_back([m = manager.get()] { m->WorkerLoop(); });
  }
  return manager;
}

absl::Status JobManager::Recover() {
  absl::StatusOr<std::vector<v1::Job>> jobs =
      store_->JobsInStates({v1::Job::QUEUED, v1::Job::RUNNING});
  if (!jobs.ok()) return jobs.status();
  for (v1::Job& job : *jobs) {
    const std::string id = std::string(std::string_view(job.name()).substr(5));
    if (job.state() == v1::Job::RUNNING) {
      if (job.attempt() >= options_.max_attempts) {
        job.set_state(v1::Job::FAILED);
        job.mutable_error()->set_code(static_cast<int>(absl::StatusCode::kAborted));
        job.mutable_error()->set_message(absl::StrCat("interrupted by a server crash in each of ",
                                                      job.attempt(), " attempts; not retried"));
        SetTime(job.mutable_end_time(), absl::Now());
        if (absl::Status s = store_->UpdateJob(id, job); !s.ok()) return s;
        LogEvent({{"event", "job"},
                  {"job", job.name()},
                  {"from", "RUNNING"},
                  {"to", "FAILED"},
                  {"reason", "too many interrupted attempts"}});
        continue;
      }
      job.set_state(v1::Job::QUEUED);
      job.clear_progress();
      job.clear_start_time();
      if (absl::Status s = store_->UpdateJob(id, job); !s.ok()) return s;
      LogEvent({{"event", "job"},
                {"job", job.name()},
                {"from", "RUNNING"},
                {"to", "QUEUED"},
                {"reason", "interrupted by a restart"},
                {"attempt", absl::StrCat(job.attempt())}});
    }
    queue_.push_back(id);
    active_[id].job = std::move(job);
  }
  if (absl::StatusOr<std::map<v1::Job::State, int64_t>> counts = store_->CountJobsByState();
      counts.ok()) {
    for (v1::Job::State s : {v1::Job::QUEUED, v1::Job::RUNNING, v1::Job::SUCCEEDED, v1::Job::FAILED,
                             v1::Job::CANCELLED}) {
      metrics_->SetJobs(JobStateName(s), counts->contains(s) ? counts->at(s) : 0);
    }
  }
  UpdateQueueMetricLocked();
  if (!queue_.empty()) {
    LogEvent({{"event", "recovered"}, {"queued", absl::StrCat(queue_.size())}});
  }
  return absl::OkStatus();
}

JobManager::~JobManager() {
  Shutdown();
  // Pending database and disk calls finish (their callbacks reply to clients) before the stores go.
  db_pool_.reset();
  disk_pool_.reset();
}

void JobManager::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    for (auto& [id, active] : active_) {
      if (active.context != nullptr) active.context->Cancel();
    }
  }
  queue_ready_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

std::string JobManager::NewId() {
  std::lock_guard lock(mutex_);
  return absl::StrCat(absl::Hex(random_(), absl::kZeroPad16));
}

void JobManager::UpdateQueueMetricLocked() {
  metrics_->SetQueueDepth(static_cast<int64_t>(queue_.size()));
}

// --- uploads ---------------------------------------------------------------------------------

void JobManager::StartUpload(const v1::StartUploadRequest& request, Done<v1::Upload> done) {
  db_pool_->Post([this, request, done = std::move(done)]() -> void {
    if (request.size_bytes() <= 0) {
      return done(absl::InvalidArgumentError(
          absl::StrCat("size_bytes = ", request.size_bytes(), ": expected more than 0")));
    }
    if (request.size_bytes() > options_.max_upload_bytes) {
      return done(absl::ResourceExhaustedError(absl::StrCat("size_bytes = ", request.size_bytes(),
                                                            ": more than the server's limit of ",
                                                            options_.max_upload_bytes, " bytes")));
    }
    if (!IsSha256Hex(request.sha256())) {
      return done(absl::InvalidArgumentError(absl::StrCat("sha256: expected 64 hex digits, got '",
                                                          request.sha256().substr(0, 80), "'")));
    }
    if (!v1::Upload::Format_IsValid(request.format())) {
      return done(absl::InvalidArgumentError(
          absl::StrCat("format = ", request.format(), ": not an Upload.Format")));
    }
    if (request.file_name().size() > 1024) {
      return done(absl::InvalidArgumentError("file_name: longer than 1024 bytes"));
    }
    if (request.request_id().size() > 128) {
      return done(absl::InvalidArgumentError("request_id: longer than 128 bytes"));
    }
    const std::string sha = absl::AsciiStrToLower(request.sha256());
    if (!request.request_id().empty()) {
      absl::StatusOr<std::optional<v1::Upload>> existing =
          store_->FindUploadByRequestId(request.request_id());
      if (!existing.ok()) return done(existing.status());
      if (existing->has_value()) {
        if ((*existing)->size_bytes() != request.size_bytes() || (*existing)->sha256() != sha) {
          return done(absl::AlreadyExistsError(absl::StrCat("request_id: '", request.request_id(),
                                                            "' was used for ", (*existing)->name(),
                                                            " with another size or sha256")));
        }
        return done(**existing);
      }
    }
    const std::string id = NewId();
    v1::Upload upload;
    upload.set_name(absl::StrCat("uploads/", id));
    upload.set_size_bytes(request.size_bytes());
    upload.set_sha256(sha);
    upload.set_format(request.format());
    upload.set_file_name(request.file_name());
    upload.set_committed_size(0);
    upload.set_chunk_size(options_.chunk_size);
    upload.set_state(v1::Upload::ACTIVE);
    SetTime(upload.mutable_create_time(), absl::Now());
    if (absl::Status s = store_->CreateUpload(id, request.request_id(), upload); !s.ok()) {
      if (s.code() == absl::StatusCode::kAlreadyExists && !request.request_id().empty()) {
        // A concurrent StartUpload with the same request_id won the insert: answer as it did.
        absl::StatusOr<std::optional<v1::Upload>> winner =
            store_->FindUploadByRequestId(request.request_id());
        if (winner.ok() && winner->has_value()) return done(**winner);
      }
      return done(s);
    }
    LogEvent({{"event", "upload"},
              {"upload", upload.name()},
              {"state", "ACTIVE"},
              {"size_bytes", absl::StrCat(upload.size_bytes())}});
    done(std::move(upload));
  });
}

std::shared_ptr<std::mutex> JobManager::UploadMutex(const std::string& id) {
  std::lock_guard lock(uploads_mutex_);
  std::shared_ptr<std::mutex> m = upload_mutexes_[id].lock();
  if (!m) {
    m = std::make_shared<std::mutex>();
    upload_mutexes_[id] = m;
  }
  if (upload_mutexes_.size() > 1024) {
    std::erase_if(upload_mutexes_, [](const auto& e) { return e.second.expired(); });
  }
  return m;
}

void JobManager::WriteUploadChunk(std::string name, int64_t write_offset, std::string data,
                                  std::optional<uint32_t> crc32c, Done<v1::Upload> done) {
  disk_pool_->Post(
      [this, name = std::move(name), write_offset, data = std::move(data), crc32c,
       done = std::move(done)] { done(WriteChunkNow(name, write_offset, data, crc32c)); });
}

absl::StatusOr<v1::Upload> JobManager::WriteChunkNow(const std::string& name, int64_t offset,
                                                     const std::string& data,
                                                     std::optional<uint32_t> crc) {
  absl::StatusOr<std::string> id = ParseName(name, "uploads", "name");
  if (!id.ok()) return id.status();
  std::shared_ptr<std::mutex> upload_mutex = UploadMutex(*id);
  std::lock_guard lock(*upload_mutex);
  absl::StatusOr<v1::Upload> upload = store_->GetUpload(*id);
  if (!upload.ok()) return upload.status();
  if (upload->state() == v1::Upload::COMPLETE) {
    if (data.empty() && offset == upload->size_bytes()) return upload;
    return absl::FailedPreconditionError(absl::StrCat(name, " is complete; it takes no more data"));
  }
  if (offset != upload->committed_size()) {
    v1::UploadOffsetMismatch detail;
    detail.set_upload(name);
    detail.set_committed_size(upload->committed_size());
    return WithPayload(absl::FailedPreconditionError(
                           absl::StrCat("write_offset = ", offset, ": expected the committed size ",
                                        upload->committed_size(), " of ", name)),
                       detail);
  }
  if (static_cast<int64_t>(data.size()) > options_.chunk_size) {
    return absl::InvalidArgumentError(absl::StrCat(
        "data: ", data.size(), " bytes, more than the chunk_size of ", options_.chunk_size));
  }
  if (offset + static_cast<int64_t>(data.size()) > upload->size_bytes()) {
    return absl::InvalidArgumentError(
        absl::StrCat("data: ends at byte ", offset + static_cast<int64_t>(data.size()),
                     ", beyond the declared size_bytes ", upload->size_bytes()));
  }
  if (crc && Crc32c(data) != *crc) {
    return absl::DataLossError(absl::StrCat("crc32c = ", *crc, ": the data's CRC-32C is ",
                                            Crc32c(data), "; the chunk was not stored"));
  }
  if (data.empty()) return upload;
  if (absl::Status s = blobs_->WriteUploadChunk(*id, offset, data); !s.ok()) return s;
  metrics_->AddUploadBytes(static_cast<int64_t>(data.size()));
  upload->set_committed_size(offset + static_cast<int64_t>(data.size()));
  if (upload->committed_size() == upload->size_bytes()) {
    absl::StatusOr<std::string> sha = blobs_->UploadSha256(*id);
    if (!sha.ok()) return sha.status();
    if (*sha != upload->sha256()) {
      // The bytes are not the file the client declared: start again rather than keep bad data.
      if (absl::Status s = blobs_->ResetUpload(*id); !s.ok()) return s;
      upload->set_committed_size(0);
      if (absl::Status s = store_->UpdateUpload(*id, *upload); !s.ok()) return s;
      LogEvent({{"event", "upload"},
                {"upload", name},
                {"state", "ACTIVE"},
                {"reason", "sha256 mismatch, reset"}});
      return absl::DataLossError(absl::StrCat("sha256: the uploaded bytes hash to ", *sha,
                                              ", not the declared ", upload->sha256(),
                                              "; the upload starts again from byte 0"));
    }
    if (absl::Status s = blobs_->CompleteUpload(*id); !s.ok()) return s;
    upload->set_state(v1::Upload::COMPLETE);
    LogEvent({{"event", "upload"}, {"upload", name}, {"state", "COMPLETE"}});
  }
  // Acknowledged only after both the bytes and the committed size are durable.
  if (absl::Status s = store_->UpdateUpload(*id, *upload); !s.ok()) return s;
  return upload;
}

void JobManager::QueryUpload(std::string name, Done<v1::Upload> done) {
  db_pool_->Post([this, name = std::move(name), done = std::move(done)]() -> void {
    absl::StatusOr<std::string> id = ParseName(name, "uploads", "name");
    if (!id.ok()) return done(id.status());
    done(store_->GetUpload(*id));
  });
}

// --- jobs ------------------------------------------------------------------------------------

void JobManager::CreateJob(const v1::CreateJobRequest& request, Done<v1::Job> done) {
  db_pool_->Post([this, request, done = std::move(done)] { done(CreateJobNow(request)); });
}

absl::StatusOr<v1::Job> JobManager::CreateJobNow(const v1::CreateJobRequest& request) {
  absl::StatusOr<std::string> upload_id = ParseName(request.upload(), "uploads", "upload");
  if (!upload_id.ok()) return upload_id.status();
  if (request.request_id().size() > 128) {
    return absl::InvalidArgumentError("request_id: longer than 128 bytes");
  }
  if (absl::StatusOr<pipeline::ReconstructOptions> o = ToLibraryOptions(request.options());
      !o.ok()) {
    return o.status();
  }
  std::lock_guard create_lock(create_mutex_);
  if (!request.request_id().empty()) {
    absl::StatusOr<std::optional<v1::Job>> existing =
        store_->FindJobByRequestId(request.request_id());
    if (!existing.ok()) return existing.status();
    if (existing->has_value()) {
      return GetJobNow(std::string(std::string_view((*existing)->name()).substr(5)));
    }
  }
  absl::StatusOr<v1::Upload> upload = store_->GetUpload(*upload_id);
  if (!upload.ok()) {
    return absl::Status(upload.status().code(),
                        absl::StrCat("upload: ", upload.status().message()));
  }
  if (upload->state() != v1::Upload::COMPLETE) {
    return absl::FailedPreconditionError(
        absl::StrCat("upload: ", request.upload(), " is not complete (", upload->committed_size(),
                     " of ", upload->size_bytes(), " bytes)"));
  }
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return absl::UnavailableError("the server is shutting down");
    if (static_cast<int>(queue_.size()) + reserved_ >= options_.max_queued) {
      return absl::ResourceExhaustedError(absl::StrCat("the job queue is full (", queue_.size(),
                                                       " of --max-queued ", options_.max_queued,
                                                       " waiting); retry later"));
    }
    ++reserved_;
  }
  const std::string id = NewId();
  v1::Job job;
  job.set_name(absl::StrCat("jobs/", id));
  job.set_upload(request.upload());
  job.set_state(v1::Job::QUEUED);
  *job.mutable_options() = request.options();
  SetTime(job.mutable_create_time(), absl::Now());
  job.set_request_id(request.request_id());
  absl::Status stored = store_->CreateJob(id, job);
  {
    std::lock_guard lock(mutex_);
    --reserved_;
    if (stored.ok()) {
      active_[id].job = job;
      queue_.push_back(id);
      UpdateQueueMetricLocked();
    }
  }
  if (!stored.ok()) return stored;
  queue_ready_.notify_one();
  metrics_->JobMoved("", "QUEUED");
  LogEvent({{"event", "job"},
            {"job", job.name()},
            {"from", ""},
            {"to", "QUEUED"},
            {"upload", job.upload()}});
  return job;
}

absl::StatusOr<v1::Job> JobManager::GetJobNow(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = active_.find(id); it != active_.end()) return it->second.job;
  }
  return store_->GetJob(id);
}

void JobManager::GetJob(std::string name, Done<v1::Job> done) {
  db_pool_->Post([this, name = std::move(name), done = std::move(done)]() -> void {
    absl::StatusOr<std::string> id = ParseName(name, "jobs", "name");
    if (!id.ok()) return done(id.status());
    done(GetJobNow(*id));
  });
}

void JobManager::ListJobs(const v1::ListJobsRequest& request, Done<v1::ListJobsResponse> done) {
  db_pool_->Post([this, request, done = std::move(done)]() -> void {
    if (request.page_size() < 0) {
      return done(absl::InvalidArgumentError(
          absl::StrCat("page_size = ", request.page_size(), ": expected 0 or more")));
    }
    const int page_size = request.page_size() == 0 ? 50 : std::min(request.page_size(), 1000);
    int64_t before = 0;
    if (!request.page_token().empty()) {
      std::string decoded;
      if (!absl::WebSafeBase64Unescape(request.page_token(), &decoded) ||
          !absl::StartsWith(decoded, Absl(kPageTokenPrefix)) ||
          !absl::SimpleAtoi(absl::string_view(decoded).substr(kPageTokenPrefix.size()), &before) ||
          before <= 0) {
        return done(
            absl::InvalidArgumentError("page_token: not a next_page_token returned by ListJobs"));
      }
    }
    absl::StatusOr<std::vector<v1::Job::State>> states = ParseFilter(request.filter());
    if (!states.ok()) return done(states.status());
    absl::StatusOr<JobPage> page = store_->ListJobs(*states, before, page_size);
    if (!page.ok()) return done(page.status());
    v1::ListJobsResponse response;
    {
      std::lock_guard lock(mutex_);
      for (v1::Job& job : page->jobs) {
        auto it = active_.find(std::string(std::string_view(job.name()).substr(5)));
        *response.add_jobs() = it != active_.end() ? it->second.job : std::move(job);
      }
    }
    if (page->next_before > 0) {
      response.set_next_page_token(
          absl::WebSafeBase64Escape(absl::StrCat(Absl(kPageTokenPrefix), page->next_before)));
    }
    done(std::move(response));
  });
}

void JobManager::DeleteJob(std::string name, std::function<void(absl::Status)> done) {
  db_pool_->Post([this, name = std::move(name), done = std::move(done)]() -> void {
    absl::StatusOr<std::string> id = ParseName(name, "jobs", "name");
    if (!id.ok()) return done(id.status());
    {
      std::lock_guard lock(mutex_);
      if (auto it = active_.find(*id); it != active_.end()) {
        return done(absl::FailedPreconditionError(
            absl::StrCat(name, " is ", JobStateName(it->second.job.state()),
                         "; cancel it and wait for it to end before deleting it")));
      }
    }
    absl::StatusOr<v1::Job> job = store_->GetJob(*id);
    if (!job.ok()) return done(job.status());
    // The record goes first, so that nothing is listed whose files are gone.
    if (absl::Status s = store_->DeleteJob(*id); !s.ok()) return done(s);
    if (absl::Status s = blobs_->DeleteArtifacts(*id); !s.ok()) {
      LogEvent({{"event", "delete_artifacts_failed"}, {"job", name}, {"error", s.ToString()}});
    }
    metrics_->JobMoved(JobStateName(job->state()), "");
    LogEvent({{"event", "job"},
              {"job", name},
              {"from", std::string(JobStateName(job->state()))},
              {"to", "DELETED"}});
    done(absl::OkStatus());
  });
}

void JobManager::CancelJob(std::string name, Done<v1::Job> done) {
  db_pool_->Post(
      [this, name = std::move(name), done = std::move(done)] { done(CancelJobNow(name)); });
}

absl::StatusOr<v1::Job> JobManager::CancelJobNow(const std::string& name) {
  absl::StatusOr<std::string> id = ParseName(name, "jobs", "name");
  if (!id.ok()) return id.status();
  v1::Job cancelled;
  {
    std::lock_guard lock(mutex_);
    auto it = active_.find(*id);
    if (it == active_.end()) return store_->GetJob(*id);  // ended already: nothing to do
    ActiveJob& active = it->second;
    active.cancel_requested = true;
    if (std::erase(queue_, *id) == 0) {
      // A worker has it (running, or about to start, in which case it sees cancel_requested).
      if (active.context != nullptr) active.context->Cancel();
      return active.job;  // the worker ends it CANCELLED at its next check
    }
    // Still waiting: it ends here.
    UpdateQueueMetricLocked();
    cancelled = active.job;
  }
  cancelled.set_state(v1::Job::CANCELLED);
  cancelled.mutable_error()->set_code(static_cast<int>(absl::StatusCode::kCancelled));
  cancelled.mutable_error()->set_message("cancelled by CancelJob before it started");
  SetTime(cancelled.mutable_end_time(), absl::Now());
  Transition(*id, cancelled, v1::Job::QUEUED);
  return cancelled;
}

void JobManager::GetJobResult(std::string name, Done<v1::JobResultView> done) {
  db_pool_->Post([this, name = std::move(name), done = std::move(done)]() -> void {
    std::string_view job_name = name;
    if (job_name.ends_with("/result")) job_name.remove_suffix(7);
    absl::StatusOr<std::string> id = ParseName(job_name, "jobs", "name");
    if (!id.ok()) return done(id.status());
    absl::StatusOr<v1::Job> job = GetJobNow(*id);
    if (!job.ok()) return done(job.status());
    if (job->state() != v1::Job::SUCCEEDED) {
      return done(absl::FailedPreconditionError(
          absl::StrCat(job->name(), " is ", JobStateName(job->state()),
                       "; a result exists once it has SUCCEEDED")));
    }
    v1::JobResultView view;
    view.set_name(absl::StrCat(job->name(), "/result"));
    *view.mutable_summary() = job->result();
    disk_pool_->Post([this, id = *id, view = std::move(view), done = std::move(done)]() mutable {
      absl::StatusOr<int64_t> size = blobs_->ArtifactSize(id, kCurvesFile);
      if (!size.ok()) {
        // A job of a server version without curves: zero curves (a single offset 0).
        view.mutable_curves()->add_curve_offsets(0);
        view.mutable_curves()->add_adjacent_offsets(0);
        return done(std::move(view));
      }
      absl::StatusOr<std::string> bytes = blobs_->ReadArtifact(id, kCurvesFile, 0, *size);
      if (!bytes.ok() || !view.mutable_curves()->ParseFromString(*bytes)) {
        return done(
            absl::DataLossError(absl::StrCat(view.name(), ": the stored curves are unreadable")));
      }
      done(std::move(view));
    });
  });
}

// --- artifacts -------------------------------------------------------------------------------

void JobManager::OpenArtifact(const v1::ReadArtifactRequest& request, Done<ArtifactRef> done) {
  db_pool_->Post([this, request, done = std::move(done)]() -> void {
    absl::StatusOr<std::string> id = ParseName(request.job(), "jobs", "job");
    if (!id.ok()) return done(id.status());
    if (request.kind() == v1::ARTIFACT_KIND_UNSPECIFIED ||
        !v1::ArtifactKind_IsValid(request.kind())) {
      return done(absl::InvalidArgumentError(
          absl::StrCat("kind = ", request.kind(),
                       ": expected one of MESH_DRACO, MESH_GLB, MESH_PLY, CURVES, "
                       "PRIMITIVES, LABELS, REPORT")));
    }
    if (request.read_offset() < 0) {
      return done(absl::InvalidArgumentError(
          absl::StrCat("read_offset = ", request.read_offset(), ": expected 0 or more")));
    }
    absl::StatusOr<v1::Job> job = GetJobNow(*id);
    if (!job.ok()) return done(job.status());
    if (job->state() != v1::Job::SUCCEEDED) {
      return done(absl::FailedPreconditionError(
          absl::StrCat(job->name(), " is ", JobStateName(job->state()),
                       "; artifacts exist once it has SUCCEEDED")));
    }
    const std::string kind_name = v1::ArtifactKind_Name(request.kind());
    for (const v1::Artifact& a : job->result().artifacts()) {
      if (a.kind() != request.kind()) continue;
      if (request.read_offset() > a.size_bytes()) {
        return done(absl::OutOfRangeError(absl::StrCat("read_offset = ", request.read_offset(),
                                                       ": beyond the ", a.size_bytes(),
                                                       " bytes of ", a.file_name())));
      }
      return done(ArtifactRef{*id, a.file_name(), a.size_bytes(), a.sha256()});
    }
    std::string_view file;
    for (const KindFile& k : kKindFiles) {
      if (k.kind == request.kind()) file = k.file;
    }
    done(absl::NotFoundError(absl::StrCat(job->name(), " has no ", kind_name, " artifact: ",
                                          Absl(file), " is not produced by this server version")));
  });
}

void JobManager::ReadArtifactChunk(const ArtifactRef& artifact, int64_t offset,
                                   Done<v1::ArtifactChunk> done) {
  disk_pool_->Post([this, artifact, offset, done = std::move(done)]() -> void {
    absl::StatusOr<std::string> data =
        blobs_->ReadArtifact(artifact.job_id, artifact.file_name, offset,
                             std::min<int64_t>(options_.chunk_size, artifact.size_bytes - offset));
    if (!data.ok()) {
      // The job's record says the file exists: its absence is lost data, not a client error.
      return done(absl::DataLossError(
          absl::StrCat("artifact ", artifact.file_name, ": ", data.status().message())));
    }
    v1::ArtifactChunk chunk;
    chunk.set_offset(offset);
    chunk.set_crc32c(Crc32c(*data));
    chunk.set_size_bytes(artifact.size_bytes);
    chunk.set_sha256(artifact.sha256);
    chunk.set_data(*std::move(data));
    done(std::move(chunk));
  });
}

// --- watchers --------------------------------------------------------------------------------

uint64_t JobManager::Watch(std::string name, Watcher watcher,
                           std::function<void(absl::Status)> on_error,
                           std::atomic<uint64_t>* token_out) {
  uint64_t token;
  {
    std::lock_guard lock(mutex_);
    token = next_token_++;
    watchers_[token] = WatcherEntry{"", std::move(watcher)};
  }
  if (token_out != nullptr) token_out->store(token);
  db_pool_->Post([this, token, name = std::move(name), on_error = std::move(on_error)]() -> void {
    absl::Status error;
    {
      // Registered and first called under the lock that every notification takes: nothing is
      // missed, nothing arrives out of order, and nothing after Unwatch.
      std::lock_guard lock(mutex_);
      auto entry = watchers_.find(token);
      if (entry == watchers_.end()) return;  // unwatched already
      absl::StatusOr<std::string> id = ParseName(name, "jobs", "name");
      if (id.ok()) {
        entry->second.job_id = *id;
        if (auto it = active_.find(*id); it != active_.end()) {
          entry->second.watcher(it->second.job);
          return;
        }
        // Ended (or unknown): its record no longer changes.
        absl::StatusOr<v1::Job> job = store_->GetJob(*id);
        if (job.ok()) {
          entry->second.watcher(*job);
          return;
        }
        error = job.status();
      } else {
        error = id.status();
      }
      watchers_.erase(entry);
    }
    on_error(error);
  });
  return token;
}

void JobManager::Unwatch(uint64_t token) {
  std::lock_guard lock(mutex_);
  watchers_.erase(token);
}

void JobManager::NotifyLocked(const std::string& id, const v1::Job& job) {
  for (auto& [token, entry] : watchers_) {
    if (entry.job_id == id) entry.watcher(job);
  }
}

// --- workers ---------------------------------------------------------------------------------

void JobManager::WorkerLoop() {
  for (;;) {
    std::string id;
    {
      std::unique_lock lock(mutex_);
      queue_ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      UpdateQueueMetricLocked();
    }
    RunJob(id);
  }
}

void JobManager::Transition(const std::string& id, const v1::Job& job, v1::Job::State from) {
  if (absl::Status s = store_->UpdateJob(id, job); !s.ok()) {
    LogEvent({{"event", "store_failed"}, {"job", job.name()}, {"error", s.ToString()}});
  }
  metrics_->JobMoved(JobStateName(from), JobStateName(job.state()));
  LogEvent(
      {{"event", "job"},
       {"job", job.name()},
       {"from", std::string(JobStateName(from))},
       {"to", std::string(JobStateName(job.state()))},
       {"attempt", absl::StrCat(job.attempt())},
       {"code",
        job.has_error() ? StatusCodeName(static_cast<absl::StatusCode>(job.error().code())) : "OK"},
       {"message", job.error().message()}});
  std::lock_guard lock(mutex_);
  if (IsTerminal(job.state()) || job.state() == v1::Job::QUEUED) {
    NotifyLocked(id, job);
    if (IsTerminal(job.state())) active_.erase(id);
  } else if (auto it = active_.find(id); it != active_.end()) {
    it->second.job = job;
    NotifyLocked(id, job);
  }
}

void JobManager::OnProgress(const std::string& id, std::string_view stage, double fraction) {
  std::lock_guard lock(mutex_);
  auto it = active_.find(id);
  if (it == active_.end()) return;
  ActiveJob& active = it->second;
  v1::Progress* p = active.job.mutable_progress();
  const double overall = std::clamp(pipeline::OverallFraction(stage, fraction), 0.0, 1.0);
  const bool new_stage = p->stage() != stage;
  const absl::Time now = absl::Now();
  // Watchers get a snapshot per new stage, per percent, or every 250 ms, not per chunk.
  if (!new_stage && overall - p->fraction() < 0.01 &&
      now - active.last_notified < absl::Milliseconds(250) && fraction < 1.0) {
    return;
  }
  p->set_stage(std::string(stage));
  p->set_stage_fraction(std::clamp(fraction, 0.0, 1.0));
  p->set_fraction(std::max(p->fraction(), overall));
  const double elapsed = absl::ToDoubleSeconds(now - active.started);
  if (p->fraction() > 0.02 && elapsed > 0.2) {
    SetDuration(p->mutable_eta(), elapsed * (1.0 - p->fraction()) / p->fraction());
  }
  active.last_notified = now;
  NotifyLocked(id, active.job);
}

void JobManager::RunJob(const std::string& id) {
  v1::Job job;
  int threads;
  {
    std::lock_guard lock(mutex_);
    auto it = active_.find(id);
    if (it == active_.end()) return;  // cancelled while it waited
    job = it->second.job;
    const int requested = job.options().threads();
    threads = requested > 0 ? std::min(requested, threads_per_job_) : threads_per_job_;
  }
  RunContext context(
      {.threads = threads,
       .progress = [this, &id](std::string_view stage, double f) { OnProgress(id, stage, f); },
       .deadline = options_.job_timeout > absl::ZeroDuration() ? absl::Now() + options_.job_timeout
                                                               : absl::InfiniteFuture()});
  job.set_state(v1::Job::RUNNING);
  job.set_attempt(job.attempt() + 1);
  job.clear_progress();
  job.mutable_progress()->set_stage("queued");
  SetTime(job.mutable_start_time(), absl::Now());
  {
    std::lock_guard lock(mutex_);
    ActiveJob& active = active_.at(id);
    active.job = job;
    active.context = &context;
    active.started = absl::Now();
    if (active.cancel_requested || stopping_) context.Cancel();
  }
  Transition(id, job, v1::Job::QUEUED);

  v1::JobResult result;
  const absl::Status status = Execute(job, context, result);

  bool cancel_requested;
  bool stopping;
  {
    std::lock_guard lock(mutex_);
    ActiveJob& active = active_.at(id);  // only this worker removes a claimed job
    active.context = nullptr;
    cancel_requested = active.cancel_requested;
    stopping = stopping_;
    job = active.job;  // with its last progress
  }
  const bool interrupted =
      !status.ok() && (status.code() == absl::StatusCode::kCancelled) && !cancel_requested;
  if (interrupted && stopping) {
    // Graceful shutdown: the job runs again in the next process, and this try does not count.
    job.set_state(v1::Job::QUEUED);
    job.set_attempt(job.attempt() - 1);
    job.clear_progress();
    job.clear_start_time();
    Transition(id, job, v1::Job::RUNNING);
    return;
  }
  SetTime(job.mutable_end_time(), absl::Now());
  if (status.ok()) {
    job.set_state(v1::Job::SUCCEEDED);
    *job.mutable_result() = std::move(result);
    job.mutable_progress()->set_stage("done");
    job.mutable_progress()->set_stage_fraction(1.0);
    job.mutable_progress()->set_fraction(1.0);
    job.mutable_progress()->clear_eta();
  } else {
    job.set_state(cancel_requested && status.code() == absl::StatusCode::kCancelled
                      ? v1::Job::CANCELLED
                      : v1::Job::FAILED);
    job.mutable_error()->set_code(static_cast<int>(status.code()));
    job.mutable_error()->set_message(job.state() == v1::Job::CANCELLED
                                         ? "cancelled by CancelJob"
                                         : std::string(status.message()));
    job.mutable_progress()->clear_eta();
  }
  Transition(id, job, v1::Job::RUNNING);
}

absl::Status JobManager::Execute(const v1::Job& job, RunContext& context, v1::JobResult& result) {
  const std::string id(std::string_view(job.name()).substr(5));
  const absl::Time deadline = absl::Now() + options_.test_job_delay;
  while (absl::Now() < deadline) {
    if (absl::Status s = context.Check(); !s.ok()) return s;
    absl::SleepFor(absl::Milliseconds(10));
  }
  OnProgress(id, "read", 0.0);
  absl::StatusOr<std::string> upload_id = ParseName(job.upload(), "uploads", "upload");
  if (!upload_id.ok()) return upload_id.status();
  absl::StatusOr<v1::Upload> upload = store_->GetUpload(*upload_id);
  if (!upload.ok()) return upload.status();
  io::ReadOptions read_options;
  read_options.max_points = options_.max_points;
  read_options.format = ToFormat(upload->format());
  absl::StatusOr<io::ReadResult> scan;
  {
    absl::StatusOr<std::string> bytes = blobs_->ReadUpload(*upload_id);
    if (!bytes.ok()) return bytes.status();
    const std::string name = upload->file_name().empty() ? "upload" : upload->file_name();
    scan = io::ParsePointCloud(*bytes, name, read_options);
  }
  if (!scan.ok()) {
    return absl::Status(scan.status().code(), absl::StrCat("input: ", scan.status().message()));
  }
  OnProgress(id, "read", 1.0);
  if (absl::Status s = context.Check(); !s.ok()) return s;
  absl::StatusOr<pipeline::ReconstructOptions> options = ToLibraryOptions(job.options());
  if (!options.ok()) return options.status();
  absl::StatusOr<pipeline::Reconstruction> reconstruction =
      pipeline::Reconstruct(scan->cloud, *options, context);
  if (!reconstruction.ok()) return reconstruction.status();
  for (const pipeline::StageTiming& t : reconstruction->timings) {
    metrics_->ObserveStage(t.stage, t.seconds);
  }
  OnProgress(id, "write", 0.0);
  absl::StatusOr<std::string> staging = blobs_->CreateArtifactStaging(id);
  if (!staging.ok()) return staging.status();
  const pipeline::ReportInput input{.file = upload->file_name(),
                                    .format = std::string(io::FormatName(scan->format)),
                                    .encoding = scan->encoding,
                                    .points = scan->cloud.size(),
                                    .dropped = scan->dropped};
  if (absl::Status s = pipeline::WriteArtifacts(*staging, input, *options, context.threads(),
                                                scan->cloud, *reconstruction);
      !s.ok()) {
    blobs_->DiscardStaging(*staging);
    return s;
  }
  const v1::Curves curves = ToCurvesMessage(reconstruction->curves);
  if (absl::Status s = io::WriteFileAtomically(absl::StrCat(*staging, "/", Absl(kCurvesFile)),
                                               curves.SerializeAsString());
      !s.ok()) {
    blobs_->DiscardStaging(*staging);
    return s;
  }
  if (absl::Status s = context.Check(); !s.ok()) {
    blobs_->DiscardStaging(*staging);
    return s;
  }
  if (absl::Status s = blobs_->CommitArtifacts(id, *staging); !s.ok()) {
    blobs_->DiscardStaging(*staging);
    return s;
  }
  OnProgress(id, "write", 1.0);
  result.set_points(static_cast<int64_t>(scan->cloud.size()));
  result.set_dropped_points(static_cast<int64_t>(scan->dropped));
  result.set_outliers(static_cast<int64_t>(reconstruction->estimates.outlier_count()));
  result.set_primitives(static_cast<int32_t>(reconstruction->detection.primitives.size()));
  result.set_curves(static_cast<int32_t>(reconstruction->curves.curves.size()));
  result.set_mesh_vertices(static_cast<int64_t>(reconstruction->mesh.mesh.vertices.size()));
  result.set_mesh_faces(static_cast<int64_t>(reconstruction->mesh.mesh.faces.size()));
  for (const pipeline::StageTiming& t : reconstruction->timings) {
    v1::StageTiming* timing = result.add_timings();
    timing->set_stage(t.stage);
    SetDuration(timing->mutable_duration(), t.seconds);
  }
  SetDuration(result.mutable_total_duration(), reconstruction->total_seconds);
  result.set_threads(context.threads());
  for (const KindFile& k : kKindFiles) {
    absl::StatusOr<int64_t> size = blobs_->ArtifactSize(id, k.file);
    if (!size.ok()) continue;  // this version does not write it
    absl::StatusOr<std::string> sha = blobs_->ArtifactSha256(id, k.file);
    if (!sha.ok()) return sha.status();
    v1::Artifact* a = result.add_artifacts();
    a->set_kind(k.kind);
    a->set_file_name(std::string(k.file));
    a->set_size_bytes(*size);
    a->set_sha256(*sha);
  }
  return absl::OkStatus();
}

}  // namespace primesh::server
