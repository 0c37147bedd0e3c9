// BlobStore in a local directory:
//   DIR/uploads/ID.part   an upload while it arrives (each chunk fdatasync'd before it is acked)
//   DIR/uploads/ID.blob   a complete upload (renamed from .part)
//   DIR/jobs/ID/          a job's artifacts (a staging directory DIR/jobs/.ID.staging-N renamed)
#ifndef PRIMESH_SERVER_FILE_BLOB_STORE_H_
#define PRIMESH_SERVER_FILE_BLOB_STORE_H_

#include <atomic>
#include <memory>
#include <string>

#include "server/blob_store.h"

namespace primesh::server {

class FileBlobStore final : public BlobStore {
 public:
  // Creates DIR/uploads and DIR/jobs when absent and removes stale staging directories.
  static absl::StatusOr<std::unique_ptr<FileBlobStore>> Open(const std::string& dir);

  absl::Status WriteUploadChunk(std::string_view id, int64_t offset,
                                std::string_view data) override;
  absl::Status ResetUpload(std::string_view id) override;
  absl::StatusOr<std::string> UploadSha256(std::string_view id) override;
  absl::Status CompleteUpload(std::string_view id) override;
  absl::StatusOr<std::string> ReadUpload(std::string_view id) override;
  absl::Status DeleteUpload(std::string_view id) override;
  absl::StatusOr<std::string> CreateArtifactStaging(std::string_view job_id) override;
  absl::Status CommitArtifacts(std::string_view job_id, const std::string& staging) override;
  void DiscardStaging(const std::string& staging) override;
  absl::StatusOr<std::string> ReadArtifact(std::string_view job_id, std::string_view file_name,
                                           int64_t offset, int64_t max_bytes) override;
  absl::StatusOr<int64_t> ArtifactSize(std::string_view job_id,
                                       std::string_view file_name) override;
  absl::StatusOr<std::string> ArtifactSha256(std::string_view job_id,
                                             std::string_view file_name) override;
  absl::Status DeleteArtifacts(std::string_view job_id) override;

 private:
  explicit FileBlobStore(std::string dir) : dir_(std::move(dir)) {}
  std::string PartPath(std::string_view id) const;
  std::string BlobPath(std::string_view id) const;
  std::string JobDir(std::string_view job_id) const;

  std::string dir_;
  std::atomic<uint64_t> staging_counter_{0};
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_FILE_BLOB_STORE_H_
