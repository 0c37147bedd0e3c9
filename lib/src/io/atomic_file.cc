#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"

namespace primesh::io::internal {
namespace {

absl::Status ErrnoStatus(int error, std::string_view path, std::string_view what) {
  const std::string message =
      absl::StrCat(Absl(path), ": ", Absl(what), ": ", std::strerror(error));
  switch (error) {
    case ENOENT:
    case ENOTDIR:
      return absl::NotFoundError(message);
    case EACCES:
    case EPERM:
    case EROFS:
      return absl::PermissionDeniedError(message);
    case ENOSPC:
    case EDQUOT:
      return absl::ResourceExhaustedError(message);
    case EISDIR:
      return absl::FailedPreconditionError(message);
    default:
      return absl::UnavailableError(message);
  }
}

std::string DirectoryOf(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  return dir.empty() ? std::string(".") : dir;
}

}  // namespace

absl::StatusOr<AtomicFile> AtomicFile::Create(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("cannot write a file with an empty path");
  // Hidden, and unique among the threads and processes writing the same target.
  static std::atomic<uint64_t> counter{0};
  const std::filesystem::path target(path);
  const std::string stem =
      (target.parent_path() / absl::StrCat(".", target.filename().string())).string();
  for (int attempt = 0;; ++attempt) {
    std::string temporary = absl::StrCat(stem, ".tmp.", ::getpid(), ".", counter++);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return AtomicFile(path, std::move(temporary), fd);
    const int error = errno;
    if ((error == EEXIST || error == EINTR) && attempt < 100) continue;
    return ErrnoStatus(error, path,
                       absl::StrCat("cannot create a file in '", DirectoryOf(path), "'"));
  }
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      temporary_path_(std::move(other.temporary_path_)),
      fd_(std::exchange(other.fd_, -1)),
      done_(std::exchange(other.done_, true)) {}

AtomicFile::~AtomicFile() { Discard(); }

void AtomicFile::Discard() {
  if (done_) return;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_path_.c_str());
  done_ = true;
}

absl::Status AtomicFile::Fail(int error, std::string_view what) {
  Discard();
  return ErrnoStatus(error, path_, what);
}

absl::Status AtomicFile::Append(std::string_view bytes) {
  if (done_) return absl::FailedPreconditionError(absl::StrCat(path_, ": already closed"));
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Fail(errno, "cannot write");
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return absl::OkStatus();
}

absl::Status AtomicFile::Commit() {
  if (done_) return absl::FailedPreconditionError(absl::StrCat(path_, ": already closed"));
  if (::fsync(fd_) != 0) return Fail(errno, "cannot flush to disk");
  const int fd = std::exchange(fd_, -1);
  // close() reports the errors of delayed writes on some file systems (NFS).
  if (::close(fd) != 0) return Fail(errno, "cannot close");
  if (::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    return Fail(errno, absl::StrCat("cannot rename '", temporary_path_, "' over it"));
  }
  done_ = true;
  const int dir = ::open(DirectoryOf(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return absl::OkStatus();
}

}  // namespace primesh::io::internal
