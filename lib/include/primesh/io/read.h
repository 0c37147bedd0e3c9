// Reading point clouds: PLY (ascii, binary little/big endian), XYZ / PTS / CSV text, PCD (ascii,
// binary, binary_compressed) and LAS 1.2–1.4. The format is told by the file's magic bytes, then
// by its extension. Points with a non-finite coordinate are dropped and counted.
//
//   PRIMESH_ASSIGN_OR_RETURN(io::ReadResult scan, io::ReadPointCloud("room.pcd"));
//   std::cout << scan.cloud.size() << " points, " << scan.dropped << " dropped\n";
//
// Every failure is an absl::Status that names the file, the line or byte offset of the fault and
// what was expected there: kNotFound / kPermissionDenied when the file cannot be opened,
// kInvalidArgument for an unknown format or a bad header, kDataLoss for a truncated or corrupt
// body, kUnimplemented for LAZ, kResourceExhausted beyond ReadOptions::max_points.
#ifndef PRIMESH_IO_READ_H_
#define PRIMESH_IO_READ_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"

namespace primesh::io {

enum class Format { kPly, kXyz, kPts, kCsv, kPcd, kLas, kLaz };

// "ply", "xyz", "pts", "csv", "pcd", "las", "laz".
std::string_view FormatName(Format format);

struct ReadOptions {
  // More valid points than this gives kResourceExhausted (before the body is read where the
  // header tells the count). Protects a service from a file that would not fit in memory.
  uint64_t max_points = 500'000'000;
  // The format to assume; unset = told from the magic bytes, then from the extension.
  std::optional<Format> format;
};

struct ReadResult {
  cloud::PointCloud cloud;
  Format format = Format::kPly;
  // How the body is stored: PLY "ascii" / "binary_little_endian" / "binary_big_endian"; PCD
  // "ascii" / "binary" / "binary_compressed"; text "text"; LAS "las1.<minor>/format<N>".
  std::string encoding;
  // Points dropped for a non-finite coordinate (NaN rows of organised PCD clouds among them).
  uint64_t dropped = 0;
  // The per-point fields as the file names them, in file order ("x", "y", "z", "rgb", …).
  std::vector<std::string> attributes;
};

// Reads the file at `path`. Errors are prefixed with the path.
absl::StatusOr<ReadResult> ReadPointCloud(const std::string& path, const ReadOptions& options = {});

// Parses a file's bytes; `name` is its path or name, used for the extension and in messages.
absl::StatusOr<ReadResult> ParsePointCloud(std::string_view bytes, std::string_view name,
                                           const ReadOptions& options = {});

// The format of `bytes`, from the magic bytes ("ply\n", "# .PCD"/"VERSION", "LASF") and then the
// extension of `name` (.ply .xyz .txt .pts .csv .pcd .las .laz); kInvalidArgument if neither tells.
absl::StatusOr<Format> DetectFormat(std::string_view bytes, std::string_view name);

// The parsers behind ParsePointCloud, one per format family. Messages carry the position of the
// fault but not the file name.
absl::StatusOr<ReadResult> ParsePly(std::string_view bytes, const ReadOptions& options);
absl::StatusOr<ReadResult> ParseText(std::string_view bytes, Format format,
                                     const ReadOptions& options);  // kXyz, kPts or kCsv
absl::StatusOr<ReadResult> ParsePcd(std::string_view bytes, const ReadOptions& options);
absl::StatusOr<ReadResult> ParseLas(std::string_view bytes, const ReadOptions& options);

}  // namespace primesh::io

#endif  // PRIMESH_IO_READ_H_
