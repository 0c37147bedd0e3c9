// The gRPC handlers of primesh.v1.Reconstruction (callback API). They only check the token,
// translate messages and hand the work to the JobManager; replies come from its pools. Every
// call ends in one log line and one metrics sample (method, code, latency).
#ifndef PRIMESH_SERVER_RECONSTRUCTION_SERVICE_H_
#define PRIMESH_SERVER_RECONSTRUCTION_SERVICE_H_

#include <string>

#include "absl/status/status.h"
#include "primesh/v1/reconstruction_service.grpc.pb.h"
#include "server/job_manager.h"
#include "server/metrics.h"

namespace primesh::server {

class ReconstructionService final : public v1::Reconstruction::CallbackService {
 public:
  // `auth_token` empty = no authentication.
  ReconstructionService(JobManager* manager, Metrics* metrics, std::string auth_token);

  grpc::ServerUnaryReactor* StartUpload(grpc::CallbackServerContext* context,
                                        const v1::StartUploadRequest* request,
                                        v1::Upload* response) override;
  grpc::ServerReadReactor<v1::WriteUploadRequest>* WriteUpload(grpc::CallbackServerContext* context,
                                                               v1::Upload* response) override;
  grpc::ServerUnaryReactor* WriteUploadChunk(grpc::CallbackServerContext* context,
                                             const v1::WriteUploadChunkRequest* request,
                                             v1::Upload* response) override;
  grpc::ServerUnaryReactor* QueryUpload(grpc::CallbackServerContext* context,
                                        const v1::QueryUploadRequest* request,
                                        v1::Upload* response) override;
  grpc::ServerUnaryReactor* CreateJob(grpc::CallbackServerContext* context,
                                      const v1::CreateJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* context,
                                   const v1::GetJobRequest* request, v1::Job* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* context,
                                     const v1::ListJobsRequest* request,
                                     v1::ListJobsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteJob(grpc::CallbackServerContext* context,
                                      const v1::DeleteJobRequest* request,
                                      google::protobuf::Empty* response) override;
  grpc::ServerWriteReactor<v1::Job>* WatchJob(grpc::CallbackServerContext* context,
                                              const v1::WatchJobRequest* request) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* context,
                                      const v1::CancelJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerWriteReactor<v1::ArtifactChunk>* ReadArtifact(
      grpc::CallbackServerContext* context, const v1::ReadArtifactRequest* request) override;
  grpc::ServerUnaryReactor* GetJobResult(grpc::CallbackServerContext* context,
                                         const v1::GetJobResultRequest* request,
                                         v1::JobResultView* response) override;

  // kUnauthenticated unless the call carries `authorization: Bearer <token>` (when a token is set).
  absl::Status Authorize(const grpc::CallbackServerContext& context) const;
  // Converts, logs and counts the end of a call; returns the gRPC status to finish with.
  grpc::Status Record(std::string_view method, const grpc::CallbackServerContext& context,
                      absl::Time start, const absl::Status& status) const;

  JobManager& manager() { return *manager_; }

 private:
  template <typename Response, typename Start>
  grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* context, std::string_view method,
                                  Response* response, Start start);

  JobManager* manager_;
  Metrics* metrics_;
  std::string auth_token_;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_RECONSTRUCTION_SERVICE_H_
