#include "server/reconstruction_service.h"

#include <atomic>
#include <mutex>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "primesh/core/absl_compat.h"
#include "server/log.h"
#include "server/status.h"

namespace primesh::server {
namespace {

// Constant time, so that the token cannot be guessed byte by byte from response times.
bool SameToken(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// WriteUpload: each chunk goes to the disk pool; the next read starts when it is stored.
class WriteUploadReactor final : public grpc::ServerReadReactor<v1::WriteUploadRequest> {
 public:
  WriteUploadReactor(ReconstructionService* service, grpc::CallbackServerContext* context,
                     v1::Upload* response)
      : service_(service), context_(context), response_(response), start_(absl::Now()) {
    if (absl::Status s = service_->Authorize(*context_); !s.ok()) {
      End(s);
      return;
    }
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      // The client has sent everything (or went away, in which case nobody reads the reply).
      if (name_.empty()) {
        End(absl::InvalidArgumentError("name: required in the first WriteUploadRequest"));
      } else {
        End(absl::OkStatus());
      }
      return;
    }
    if (name_.empty()) {
      if (request_.name().empty()) {
        End(absl::InvalidArgumentError("name: required in the first WriteUploadRequest"));
        return;
      }
      name_ = request_.name();
    } else if (!request_.name().empty() && request_.name() != name_) {
      End(absl::InvalidArgumentError(
          absl::StrCat("name: '", request_.name(), "' differs from the stream's ", name_)));
      return;
    }
    std::optional<uint32_t> crc;
    if (request_.has_crc32c()) crc = request_.crc32c();
    service_->manager().WriteUploadChunk(name_, request_.write_offset(),
                                         std::move(*request_.mutable_data()), crc,
                                         [this](absl::StatusOr<v1::Upload> upload) {
                                           if (!upload.ok()) {
                                             End(upload.status());
                                             return;
                                           }
                                           *response_ = *std::move(upload);
                                           StartRead(&request_);
                                         });
  }

  void OnDone() override { delete this; }

 private:
  void End(const absl::Status& status) {
    Finish(service_->Record("WriteUpload", *context_, start_, status));
  }

  ReconstructionService* service_;
  grpc::CallbackServerContext* context_;
  v1::Upload* response_;
  absl::Time start_;
  v1::WriteUploadRequest request_;
  std::string name_;
};

// WatchJob: the newest snapshot is written when the previous write is done; snapshots in between
// are superseded (a watcher wants the present, not the history).
class WatchJobReactor final : public grpc::ServerWriteReactor<v1::Job> {
 public:
  WatchJobReactor(ReconstructionService* service, grpc::CallbackServerContext* context,
                  const v1::WatchJobRequest& request)
      : service_(service), context_(context), start_(absl::Now()) {
    if (absl::Status s = service_->Authorize(*context_); !s.ok()) {
      finishing_ = true;
      End(s);
      return;
    }
    service_->manager().Watch(
        request.name(), [this](const v1::Job& job) { OnSnapshot(job); },
        [this](const absl::Status& status) {
          {
            std::lock_guard lock(mutex_);
            if (finishing_) return;
            finishing_ = true;
          }
          End(status);
        },
        &token_);
  }

  void OnWriteDone(bool ok) override {
    bool finish = false;
    {
      std::lock_guard lock(mutex_);
      writing_ = false;
      if (finishing_) return;  // OnCancel is finishing
      if (!ok || wrote_terminal_ || cancelled_) {
        finishing_ = true;
        finish = true;
      } else if (pending_) {
        WriteNextLocked();
      }
    }
    if (finish) {
      service_->manager().Unwatch(token_.load());
      End(ok && wrote_terminal_ ? absl::OkStatus()
                                : absl::CancelledError("the client stopped watching"));
    }
  }

  void OnCancel() override {
    {
      std::lock_guard lock(mutex_);
      cancelled_ = true;
      if (writing_ || finishing_) return;  // OnWriteDone ends it
      finishing_ = true;
    }
    service_->manager().Unwatch(token_.load());
    End(absl::CancelledError("the client stopped watching"));
  }

  void OnDone() override { delete this; }

 private:
  void OnSnapshot(const v1::Job& job) {
    std::lock_guard lock(mutex_);
    if (finishing_ || wrote_terminal_) return;
    pending_ = job;
    if (!writing_) WriteNextLocked();
  }

  void WriteNextLocked() {
    current_ = std::move(*pending_);
    pending_.reset();
    writing_ = true;
    wrote_terminal_ = IsTerminal(current_.state());
    StartWrite(&current_);
  }

  void End(const absl::Status& status) {
    Finish(service_->Record("WatchJob", *context_, start_, status));
  }

  ReconstructionService* service_;
  grpc::CallbackServerContext* context_;
  absl::Time start_;
  std::atomic<uint64_t> token_{0};
  std::mutex mutex_;
  std::optional<v1::Job> pending_;
  v1::Job current_;
  bool writing_ = false;
  bool wrote_terminal_ = false;
  bool finishing_ = false;
  bool cancelled_ = false;
};

// ReadArtifact: read a chunk on the disk pool, write it, repeat.
class ReadArtifactReactor final : public grpc::ServerWriteReactor<v1::ArtifactChunk> {
 public:
  ReadArtifactReactor(ReconstructionService* service, grpc::CallbackServerContext* context,
                      const v1::ReadArtifactRequest& request)
      : service_(service), context_(context), start_(absl::Now()) {
    if (absl::Status s = service_->Authorize(*context_); !s.ok()) {
      End(s);
      return;
    }
    offset_ = request.read_offset();
    service_->manager().OpenArtifact(request, [this](absl::StatusOr<ArtifactRef> artifact) {
      if (!artifact.ok()) {
        End(artifact.status());
        return;
      }
      artifact_ = *std::move(artifact);
      Next();
    });
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      End(absl::CancelledError("the client stopped reading"));
      return;
    }
    Next();
  }

  void OnCancel() override { cancelled_.store(true); }
  void OnDone() override { delete this; }

 private:
  void Next() {
    if (cancelled_.load()) {
      End(absl::CancelledError("the client stopped reading"));
      return;
    }
    if (offset_ >= artifact_.size_bytes) {
      End(absl::OkStatus());
      return;
    }
    service_->manager().ReadArtifactChunk(
        artifact_, offset_, [this](absl::StatusOr<v1::ArtifactChunk> chunk) {
          if (!chunk.ok()) {
            End(chunk.status());
            return;
          }
          if (chunk->data().empty()) {
            End(absl::DataLossError(absl::StrCat("artifact ", artifact_.file_name,
                                                 " is shorter than its recorded ",
                                                 artifact_.size_bytes, " bytes")));
            return;
          }
          chunk_ = *std::move(chunk);
          offset_ += static_cast<int64_t>(chunk_.data().size());
          StartWrite(&chunk_);
        });
  }

  void End(const absl::Status& status) {
    Finish(service_->Record("ReadArtifact", *context_, start_, status));
  }

  ReconstructionService* service_;
  grpc::CallbackServerContext* context_;
  absl::Time start_;
  ArtifactRef artifact_;
  int64_t offset_ = 0;
  v1::ArtifactChunk chunk_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace

ReconstructionService::ReconstructionService(JobManager* manager, Metrics* metrics,
                                             std::string auth_token)
    : manager_(manager), metrics_(metrics), auth_token_(std::move(auth_token)) {}

absl::Status ReconstructionService::Authorize(const grpc::CallbackServerContext& context) const {
  if (auth_token_.empty()) return absl::OkStatus();
  const auto& metadata = context.client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return absl::UnauthenticatedError("authorization: missing; expected 'Bearer <token>'");
  }
  const std::string_view value(it->second.data(), it->second.size());
  if (!value.starts_with("Bearer ") || !SameToken(value.substr(7), auth_token_)) {
    return absl::UnauthenticatedError("authorization: the bearer token is not valid");
  }
  return absl::OkStatus();
}

grpc::Status ReconstructionService::Record(std::string_view method,
                                           const grpc::CallbackServerContext& context,
                                           absl::Time start, const absl::Status& status) const {
  const double seconds = absl::ToDoubleSeconds(absl::Now() - start);
  const std::string code = absl::StatusCodeToString(status.code());
  metrics_->RecordRequest(method, code, seconds);
  LogEvent({{"event", "request"},
            {"method", std::string(method)},
            {"code", code},
            {"ms", absl::StrFormat("%.3f", seconds * 1e3)},
            {"peer", context.peer()},
            {"message", std::string(status.message())}});
  return ToGrpcStatus(status);
}

template <typename Response, typename Start>
grpc::ServerUnaryReactor* ReconstructionService::Unary(grpc::CallbackServerContext* context,
                                                       std::string_view method, Response* response,
                                                       Start start) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  const absl::Time begin = absl::Now();
  if (absl::Status s = Authorize(*context); !s.ok()) {
    reactor->Finish(Record(method, *context, begin, s));
    return reactor;
  }
  start([this, reactor, context, method, begin, response](absl::StatusOr<Response> result) {
    const absl::Status status = result.status();
    if (status.ok()) *response = *std::move(result);
    reactor->Finish(Record(method, *context, begin, status));
  });
  return reactor;
}

grpc::ServerUnaryReactor* ReconstructionService::StartUpload(grpc::CallbackServerContext* context,
                                                             const v1::StartUploadRequest* request,
                                                             v1::Upload* response) {
  return Unary(context, "StartUpload", response,
               [&](Done<v1::Upload> done) { manager_->StartUpload(*request, std::move(done)); });
}

grpc::ServerReadReactor<v1::WriteUploadRequest>* ReconstructionService::WriteUpload(
    grpc::CallbackServerContext* context, v1::Upload* response) {
  return new WriteUploadReactor(this, context, response);
}

grpc::ServerUnaryReactor* ReconstructionService::WriteUploadChunk(
    grpc::CallbackServerContext* context, const v1::WriteUploadChunkRequest* request,
    v1::Upload* response) {
  return Unary(context, "WriteUploadChunk", response, [&](Done<v1::Upload> done) {
    std::optional<uint32_t> crc;
    if (request->has_crc32c()) crc = request->crc32c();
    manager_->WriteUploadChunk(request->name(), request->write_offset(), request->data(), crc,
                               std::move(done));
  });
}

grpc::ServerUnaryReactor* ReconstructionService::QueryUpload(grpc::CallbackServerContext* context,
                                                             const v1::QueryUploadRequest* request,
                                                             v1::Upload* response) {
  return Unary(context, "QueryUpload", response, [&](Done<v1::Upload> done) {
    manager_->QueryUpload(request->name(), std::move(done));
  });
}

grpc::ServerUnaryReactor* ReconstructionService::CreateJob(grpc::CallbackServerContext* context,
                                                           const v1::CreateJobRequest* request,
                                                           v1::Job* response) {
  return Unary(context, "CreateJob", response,
               [&](Done<v1::Job> done) { manager_->CreateJob(*request, std::move(done)); });
}

grpc::ServerUnaryReactor* ReconstructionService::GetJob(grpc::CallbackServerContext* context,
                                                        const v1::GetJobRequest* request,
                                                        v1::Job* response) {
  return Unary(context, "GetJob", response,
               [&](Done<v1::Job> done) { manager_->GetJob(request->name(), std::move(done)); });
}

grpc::ServerUnaryReactor* ReconstructionService::ListJobs(grpc::CallbackServerContext* context,
                                                          const v1::ListJobsRequest* request,
                                                          v1::ListJobsResponse* response) {
  return Unary(context, "ListJobs", response, [&](Done<v1::ListJobsResponse> done) {
    manager_->ListJobs(*request, std::move(done));
  });
}

grpc::ServerUnaryReactor* ReconstructionService::DeleteJob(grpc::CallbackServerContext* context,
                                                           const v1::DeleteJobRequest* request,
                                                           google::protobuf::Empty* response) {
  return Unary(context, "DeleteJob", response, [&](Done<google::protobuf::Empty> done) {
    manager_->DeleteJob(request->name(), [done = std::move(done)](const absl::Status& s) {
      if (s.ok()) {
        done(google::protobuf::Empty());
      } else {
        done(s);
      }
    });
  });
}

grpc::ServerWriteReactor<v1::Job>* ReconstructionService::WatchJob(
    grpc::CallbackServerContext* context, const v1::WatchJobRequest* request) {
  return new WatchJobReactor(this, context, *request);
}

grpc::ServerUnaryReactor* ReconstructionService::CancelJob(grpc::CallbackServerContext* context,
                                                           const v1::CancelJobRequest* request,
                                                           v1::Job* response) {
  return Unary(context, "CancelJob", response,
               [&](Done<v1::Job> done) { manager_->CancelJob(request->name(), std::move(done)); });
}

grpc::ServerWriteReactor<v1::ArtifactChunk>* ReconstructionService::ReadArtifact(
    grpc::CallbackServerContext* context, const v1::ReadArtifactRequest* request) {
  return new ReadArtifactReactor(this, context, *request);
}

grpc::ServerUnaryReactor* ReconstructionService::GetJobResult(
    grpc::CallbackServerContext* context, const v1::GetJobResultRequest* request,
    v1::JobResultView* response) {
  return Unary(context, "GetJobResult", response, [&](Done<v1::JobResultView> done) {
    manager_->GetJobResult(request->name(), std::move(done));
  });
}

}  // namespace primesh::server
