// Where the bytes live: upload files while and after they arrive, and the artifact directory of
// every finished job. Behind an interface so that shared storage can serve several replicas; the
// embedded default is FileBlobStore (file_blob_store.h).
//
// Durability contract: when WriteUploadChunk or CommitArtifacts returns OK the bytes survive a
// crash of the process (and, for FileBlobStore, of the machine: they are fsync'd).
#ifndef PRIMESH_SERVER_BLOB_STORE_H_
#define PRIMESH_SERVER_BLOB_STORE_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace primesh::server {

class BlobStore {
 public:
  virtual ~BlobStore() = default;

  // Writes `data` at `offset` of upload `id`'s partial file (created when absent) and cuts the
  // file after it, so that bytes of an unacknowledged earlier attempt never survive.
  virtual absl::Status WriteUploadChunk(std::string_view id, int64_t offset,
                                        std::string_view data) = 0;
  // Empties the partial file (after a whole-file checksum mismatch).
  virtual absl::Status ResetUpload(std::string_view id) = 0;
  // The SHA-256 (hex) of the partial file.
  virtual absl::StatusOr<std::string> UploadSha256(std::string_view id) = 0;
  // Makes the partial file the upload's complete blob (atomically).
  virtual absl::Status CompleteUpload(std::string_view id) = 0;
  // The whole complete blob.
  virtual absl::StatusOr<std::string> ReadUpload(std::string_view id) = 0;
  virtual absl::Status DeleteUpload(std::string_view id) = 0;

  // A new empty local directory into which the job's artifacts are written before
  // CommitArtifacts publishes them.
  virtual absl::StatusOr<std::string> CreateArtifactStaging(std::string_view job_id) = 0;
  // Publishes the staging directory as the job's artifacts, replacing an earlier attempt's.
  virtual absl::Status CommitArtifacts(std::string_view job_id, const std::string& staging) = 0;
  // Removes a staging directory that will not be committed.
  virtual void DiscardStaging(const std::string& staging) = 0;
  // Up to `max_bytes` of artifact `file_name` of the job from `offset` (fewer at its end).
  virtual absl::StatusOr<std::string> ReadArtifact(std::string_view job_id,
                                                   std::string_view file_name, int64_t offset,
                                                   int64_t max_bytes) = 0;
  // The size and SHA-256 of a committed artifact; kNotFound when the job has no such file.
  virtual absl::StatusOr<int64_t> ArtifactSize(std::string_view job_id,
                                               std::string_view file_name) = 0;
  virtual absl::StatusOr<std::string> ArtifactSha256(std::string_view job_id,
                                                     std::string_view file_name) = 0;
  virtual absl::Status DeleteArtifacts(std::string_view job_id) = 0;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_BLOB_STORE_H_
