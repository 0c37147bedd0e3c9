#include "server/file_blob_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "server/sha256.h"

namespace primesh::server {
namespace {

namespace fs = std::filesystem;

absl::Status Errno(int error, std::string_view what, const std::string& path) {
  const std::string message = absl::StrCat(Absl(what), " ", path, ": ", std::strerror(error));
  switch (error) {
    case ENOENT:
      return absl::NotFoundError(message);
    case ENOSPC:
    case EDQUOT:
      return absl::ResourceExhaustedError(message);
    case EACCES:
    case EPERM:
    case EROFS:
      return absl::PermissionDeniedError(message);
    default:
      return absl::UnavailableError(message);
  }
}

void SyncDirectory(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Names come from the server's own id generator; this keeps a bad one from escaping the dir.
bool SafeName(std::string_view name) {
  if (name.empty() || name == "." || name == "..") return false;
  for (char c : name) {
    if (c == '/' || c == '\0') return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FileBlobStore>> FileBlobStore::Open(const std::string& dir) {
  std::error_code error;
  for (const char* sub : {"uploads", "jobs"}) {
    fs::create_directories(fs::path(dir) / sub, error);
    if (error) {
      return absl::UnavailableError(
          absl::StrCat("cannot create ", (fs::path(dir) / sub).string(), ": ", error.message()));
    }
  }
  // Staging directories of jobs interrupted by a crash: their jobs run again from the start.
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "jobs", error)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(".") && name.find(".staging-") != std::string::npos) {
      fs::remove_all(entry.path(), error);
    }
  }
  return std::unique_ptr<FileBlobStore>(new FileBlobStore(dir));
}

std::string FileBlobStore::PartPath(std::string_view id) const {
  return absl::StrCat(dir_, "/uploads/", Absl(id), ".part");
}
std::string FileBlobStore::BlobPath(std::string_view id) const {
  return absl::StrCat(dir_, "/uploads/", Absl(id), ".blob");
}
std::string FileBlobStore::JobDir(std::string_view job_id) const {
  return absl::StrCat(dir_, "/jobs/", Absl(job_id));
}

absl::Status FileBlobStore::WriteUploadChunk(std::string_view id, int64_t offset,
                                             std::string_view data) {
  if (!SafeName(id)) return absl::InvalidArgumentError("bad upload id");
  const std::string path = PartPath(id);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Errno(errno, "cannot open", path);
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::pwrite(fd, data.data() + done, data.size() - done, offset + done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      return Errno(error, "cannot write", path);
    }
    done += static_cast<size_t>(n);
  }
  // Bytes past this chunk can only be from a write that was never acknowledged.
  if (::ftruncate(fd, offset + static_cast<int64_t>(data.size())) != 0 || ::fdatasync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    return Errno(error, "cannot sync", path);
  }
  ::close(fd);
  if (offset == 0) SyncDirectory(dir_ + "/uploads");  // the new file's directory entry
  return absl::OkStatus();
}

absl::Status FileBlobStore::ResetUpload(std::string_view id) {
  if (!SafeName(id)) return absl::InvalidArgumentError("bad upload id");
  const std::string path = PartPath(id);
  if (::truncate(path.c_str(), 0) != 0 && errno != ENOENT)
    return Errno(errno, "cannot reset", path);
  return absl::OkStatus();
}

absl::StatusOr<std::string> FileBlobStore::UploadSha256(std::string_view id) {
  return Sha256File(PartPath(id));
}

absl::Status FileBlobStore::CompleteUpload(std::string_view id) {
  if (!SafeName(id)) return absl::InvalidArgumentError("bad upload id");
  const std::string part = PartPath(id);
  const std::string blob = BlobPath(id);
  if (::rename(part.c_str(), blob.c_str()) != 0) {
    // A retry after a crash between the rename and the database update finds it done.
    if (errno == ENOENT && ::access(blob.c_str(), F_OK) == 0) return absl::OkStatus();
    return Errno(errno, "cannot rename", part);
  }
  SyncDirectory(dir_ + "/uploads");
  return absl::OkStatus();
}

absl::StatusOr<std::string> FileBlobStore::ReadUpload(std::string_view id) {
  if (!SafeName(id)) return absl::InvalidArgumentError("bad upload id");
  const std::string path = BlobPath(id);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Errno(errno, "cannot open", path);
  const off_t size = ::lseek(fd, 0, SEEK_END);
  std::string bytes(static_cast<size_t>(size < 0 ? 0 : size), '\0');
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      return Errno(error, "cannot read", path);
    }
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  return bytes;
}

absl::Status FileBlobStore::DeleteUpload(std::string_view id) {
  if (!SafeName(id)) return absl::InvalidArgumentError("bad upload id");
  std::error_code error;
  fs::remove(PartPath(id), error);
  fs::remove(BlobPath(id), error);
  return absl::OkStatus();
}

absl::StatusOr<std::string> FileBlobStore::CreateArtifactStaging(std::string_view job_id) {
  if (!SafeName(job_id)) return absl::InvalidArgumentError("bad job id");
  const std::string path =
      absl::StrCat(dir_, "/jobs/.", Absl(job_id), ".staging-", ::getpid(), "-", staging_counter_++);
  std::error_code error;
  fs::remove_all(path, error);
  fs::create_directories(path, error);
  if (error)
    return absl::UnavailableError(absl::StrCat("cannot create ", path, ": ", error.message()));
  return path;
}

absl::Status FileBlobStore::CommitArtifacts(std::string_view job_id, const std::string& staging) {
  if (!SafeName(job_id)) return absl::InvalidArgumentError("bad job id");
  SyncDirectory(staging);  // the files themselves are fsync'd by their writer
  const std::string target = JobDir(job_id);
  std::error_code error;
  fs::remove_all(target, error);  // an earlier, interrupted attempt's
  if (::rename(staging.c_str(), target.c_str()) != 0) return Errno(errno, "cannot rename", staging);
  SyncDirectory(dir_ + "/jobs");
  return absl::OkStatus();
}

void FileBlobStore::DiscardStaging(const std::string& staging) {
  std::error_code error;
  fs::remove_all(staging, error);
}

absl::StatusOr<std::string> FileBlobStore::ReadArtifact(std::string_view job_id,
                                                        std::string_view file_name, int64_t offset,
                                                        int64_t max_bytes) {
  if (!SafeName(job_id) || !SafeName(file_name)) return absl::InvalidArgumentError("bad name");
  const std::string path = absl::StrCat(JobDir(job_id), "/", Absl(file_name));
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Errno(errno, "cannot open", path);
  std::string bytes(static_cast<size_t>(max_bytes), '\0');
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, offset + done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      return Errno(error, "cannot read", path);
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  bytes.resize(done);
  return bytes;
}

absl::StatusOr<int64_t> FileBlobStore::ArtifactSize(std::string_view job_id,
                                                    std::string_view file_name) {
  if (!SafeName(job_id) || !SafeName(file_name)) return absl::InvalidArgumentError("bad name");
  std::error_code error;
  const auto size = fs::file_size(fs::path(JobDir(job_id)) / std::string(file_name), error);
  if (error) return absl::NotFoundError(absl::StrCat(Absl(file_name), ": ", error.message()));
  return static_cast<int64_t>(size);
}

absl::StatusOr<std::string> FileBlobStore::ArtifactSha256(std::string_view job_id,
                                                          std::string_view file_name) {
  if (!SafeName(job_id) || !SafeName(file_name)) return absl::InvalidArgumentError("bad name");
  return Sha256File(absl::StrCat(JobDir(job_id), "/", Absl(file_name)));
}

absl::Status FileBlobStore::DeleteArtifacts(std::string_view job_id) {
  if (!SafeName(job_id)) return absl::InvalidArgumentError("bad job id");
  std::error_code error;
  fs::remove_all(JobDir(job_id), error);
  if (error) return absl::UnavailableError(absl::StrCat("cannot delete: ", error.message()));
  SyncDirectory(dir_ + "/jobs");
  return absl::OkStatus();
}

}  // namespace primesh::server
