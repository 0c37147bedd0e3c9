// Helpers of the service integration tests: a temporary directory, a small generated scan, an
// in-process server and a client stub with the calls the tests repeat.
#ifndef PRIMESH_TESTS_INTEGRATION_SERVICE_ENV_H_
#define PRIMESH_TESTS_INTEGRATION_SERVICE_ENV_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "grpcpp/grpcpp.h"
#include "primesh/v1/reconstruction_service.grpc.pb.h"

namespace primesh::testing_service {

// A fresh directory under $TMPDIR, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// An XYZ text scan of the six faces of a 1 × 0.8 × 0.6 box, `points` in all, seeded; padded
// with comment lines (skipped by the reader) to at least `min_bytes`, so that a test can have a
// multi-chunk upload of a cloud that still reconstructs in well under a second.
std::string BoxScanText(int points, uint64_t seed, size_t min_bytes = 0);
void WriteFile(const std::string& path, const std::string& bytes);
std::string ReadFileBytes(const std::string& path);

std::unique_ptr<v1::Reconstruction::Stub> Connect(const std::string& address);

// A context with a deadline (every test call is bounded) and, if given, the bearer token.
std::unique_ptr<grpc::ClientContext> Context(
    const std::string& token = "", std::chrono::milliseconds timeout = std::chrono::seconds(30));

// StartUpload + one WriteUpload stream of 1 MiB chunks with their crc32c. The completed upload.
grpc::Status UploadAll(v1::Reconstruction::Stub& stub, const std::string& bytes, v1::Upload& upload,
                       const std::string& token = "");

// CreateJob for `upload`.
grpc::Status Create(v1::Reconstruction::Stub& stub, const std::string& upload, v1::Job& job,
                    const std::string& request_id = "", const std::string& token = "");

// WatchJob to the end (bounded by `timeout`); the snapshots seen.
grpc::Status WatchToEnd(v1::Reconstruction::Stub& stub, const std::string& job,
                        std::vector<v1::Job>& snapshots,
                        std::chrono::milliseconds timeout = std::chrono::seconds(60));

// Polls GetJob until the job is in `state` (or the timeout passes); true when it got there.
bool WaitForState(v1::Reconstruction::Stub& stub, const std::string& job, v1::Job::State state,
                  std::chrono::milliseconds timeout = std::chrono::seconds(30));

// The whole of one artifact through ReadArtifact from `offset`.
grpc::Status ReadWholeArtifact(v1::Reconstruction::Stub& stub, const std::string& job,
                               v1::ArtifactKind kind, std::string& bytes, int64_t offset = 0);

}  // namespace primesh::testing_service

#endif  // PRIMESH_TESTS_INTEGRATION_SERVICE_ENV_H_
