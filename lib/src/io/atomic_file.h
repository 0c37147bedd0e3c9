// Internal to io: a file that appears complete or not at all. The bytes go to a temporary file in
// the target's directory (the same file system, so the final rename is atomic); Commit() flushes
// it to disk and renames it over the target; an AtomicFile destroyed uncommitted removes it.
//
//   PRIMESH_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::Create(path));
//   PRIMESH_RETURN_IF_ERROR(file.Append(header));
//   PRIMESH_RETURN_IF_ERROR(file.Append(body));
//   return file.Commit();
//
// Errors carry the path and strerror: kNotFound when the directory does not exist,
// kPermissionDenied when it may not be written (read-only file systems included),
// kResourceExhausted when the disk or quota is full, kFailedPrecondition when the target is a
// directory, kUnavailable for other I/O errors.
#ifndef PRIMESH_IO_ATOMIC_FILE_H_
#define PRIMESH_IO_ATOMIC_FILE_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace primesh::io::internal {

class AtomicFile {
 public:
  // Creates the temporary file beside `path`, with the permissions a new file would get (0666
  // less the umask).
  static absl::StatusOr<AtomicFile> Create(const std::string& path);

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();

  // Writes all of `bytes` after those written before.
  absl::Status Append(std::string_view bytes);

  // fsyncs and closes the temporary file and renames it over the target; then fsyncs the
  // directory, best effort, so that the rename survives a crash. On failure the temporary file is
  // removed and the target left as it was. Call at most once.
  absl::Status Commit();

  const std::string& temporary_path() const { return temporary_path_; }

 private:
  AtomicFile(std::string path, std::string temporary_path, int fd)
      : path_(std::move(path)), temporary_path_(std::move(temporary_path)), fd_(fd) {}
  absl::Status Fail(int error, std::string_view what);
  void Discard();

  std::string path_;
  std::string temporary_path_;
  int fd_ = -1;
  bool done_ = false;  // committed or discarded: nothing left to clean up
};

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_ATOMIC_FILE_H_
