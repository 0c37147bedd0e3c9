#include "primesh/io/read.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"

namespace primesh::io {
namespace {

// A read-only memory map of a whole file, unmapped on destruction.
class MappedFile {
 public:
  static absl::StatusOr<MappedFile> Open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return ErrnoStatus(errno, "cannot open the file");
    struct stat st;
    if (::fstat(fd, &st) != 0) {
      const int e = errno;
      ::close(fd);
      return ErrnoStatus(e, "cannot stat the file");
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd);
      return absl::InvalidArgumentError("not a regular file");
    }
    MappedFile file;
    file.size_ = static_cast<size_t>(st.st_size);
    if (file.size_ > 0) {
      void* p = ::mmap(nullptr, file.size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        const int e = errno;
        ::close(fd);
        return ErrnoStatus(e, "cannot map the file");
      }
      ::madvise(p, file.size_, MADV_SEQUENTIAL);
      file.data_ = static_cast<const char*>(p);
    }
    ::close(fd);
    return file;
  }

  MappedFile(MappedFile&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}
  ~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
  }

  std::string_view bytes() const { return {data_, size_}; }

 private:
  MappedFile() = default;
  static absl::Status ErrnoStatus(int e, std::string_view what) {
    const std::string message = absl::StrCat(Absl(what), ": ", std::strerror(e));
    if (e == ENOENT || e == ENOTDIR) return absl::NotFoundError(message);
    if (e == EACCES || e == EPERM) return absl::PermissionDeniedError(message);
    return absl::UnavailableError(message);
  }

  const char* data_ = nullptr;
  size_t size_ = 0;
};

absl::Status WithContext(const absl::Status& s, std::string_view name) {
  return absl::Status(s.code(), absl::StrCat(Absl(name), ": ", s.message()));
}

}  // namespace

std::string_view FormatName(Format format) {
  switch (format) {
    case Format::kPly:
      return "ply";
    case Format::kXyz:
      return "xyz";
    case Format::kPts:
      return "pts";
    case Format::kCsv:
      return "csv";
    case Format::kPcd:
      return "pcd";
    case Format::kLas:
      return "las";
    case Format::kLaz:
      return "laz";
  }
  return "unknown";
}

absl::StatusOr<Format> DetectFormat(std::string_view bytes, std::string_view name) {
  const std::string ext =
      absl::AsciiStrToLower(std::filesystem::path(std::string(name)).extension().string());
  if (absl::StartsWith(Absl(bytes), "ply\n") || absl::StartsWith(Absl(bytes), "ply\r\n"))
    return Format::kPly;
  // ParseLas also refuses a LAS whose point format carries LAZ's compression bit.
  if (absl::StartsWith(Absl(bytes), "LASF")) return ext == ".laz" ? Format::kLaz : Format::kLas;
  if (absl::StartsWith(Absl(bytes), "# .PCD") || absl::StartsWith(Absl(bytes), "VERSION")) {
    return Format::kPcd;
  }
  if (ext == ".xyz" || ext == ".txt" || ext == ".asc") return Format::kXyz;
  if (ext == ".pts") return Format::kPts;
  if (ext == ".csv") return Format::kCsv;
  // A file whose extension claims a binary format but whose magic bytes disagree is corrupt or
  // mislabelled: say which magic was expected.
  if (ext == ".ply") return absl::InvalidArgumentError("byte 0: expected the PLY magic 'ply'");
  // PCD headers may open with any of their lines; the parser names what is wrong.
  if (ext == ".pcd") return Format::kPcd;
  if (ext == ".las" || ext == ".laz") {
    return absl::InvalidArgumentError("byte 0: expected the LAS signature 'LASF'");
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown point-cloud format (extension '", ext,
                   "'); expected PLY, PCD, LAS or a text file named .xyz, .txt, .pts or .csv"));
}

absl::StatusOr<ReadResult> ParsePointCloud(std::string_view bytes, std::string_view name,
                                           const ReadOptions& options) {
  absl::StatusOr<Format> format =
      options.format ? absl::StatusOr<Format>(*options.format) : DetectFormat(bytes, name);
  if (!format.ok()) return WithContext(format.status(), name);
  absl::StatusOr<ReadResult> result;
  switch (*format) {
    case Format::kPly:
      result = ParsePly(bytes, options);
      break;
    case Format::kXyz:
    case Format::kPts:
    case Format::kCsv:
      result = ParseText(bytes, *format, options);
      break;
    case Format::kPcd:
      result = ParsePcd(bytes, options);
      break;
    case Format::kLas:
      result = ParseLas(bytes, options);
      break;
    case Format::kLaz:
      result = absl::UnimplementedError(
          "LAZ (compressed LAS) is not supported; decompress it to LAS first (e.g. laszip)");
      break;
  }
  if (!result.ok()) return WithContext(result.status(), name);
  return result;
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  absl::StatusOr<MappedFile> file = MappedFile::Open(path);
  if (!file.ok()) return WithContext(file.status(), path);
  return std::string(file->bytes());
}

absl::StatusOr<ReadResult> ReadPointCloud(const std::string& path, const ReadOptions& options) {
  absl::StatusOr<MappedFile> file = MappedFile::Open(path);
  if (!file.ok()) return WithContext(file.status(), path);
  return ParsePointCloud(file->bytes(), path, options);
}

}  // namespace primesh::io
