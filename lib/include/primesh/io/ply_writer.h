// Writing per-point data as binary little-endian PLY: one `vertex` element whose properties are
// named, typed columns of equal length.
//
//   std::vector<float> radius = ...;
//   std::vector<uint8_t> outlier = ...;
//   PRIMESH_RETURN_IF_ERROR(io::WritePlyVertices("out.ply", {
//       {"x", xs}, {"y", ys}, {"z", zs}, {"radius", radius}, {"outlier", outlier}}));
//   PRIMESH_RETURN_IF_ERROR(io::WritePointCloudPly("copy.ply", cloud));
#ifndef PRIMESH_IO_PLY_WRITER_H_
#define PRIMESH_IO_PLY_WRITER_H_

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "primesh/cloud/point_cloud.h"

namespace primesh::io {

// One PLY property: its name and its values, whose element type gives the PLY type
// (uchar, char, ushort, short, uint, int, float, double).
struct PlyColumn {
  using Values = std::variant<std::span<const uint8_t>, std::span<const int8_t>,
                              std::span<const uint16_t>, std::span<const int16_t>,
                              std::span<const uint32_t>, std::span<const int32_t>,
                              std::span<const float>, std::span<const double>>;
  std::string name;
  Values values;
};

// Writes the columns as one `vertex` element, all columns being of the same length, to a
// temporary file in the same directory, flushed to disk and renamed over `path` once complete (a
// reader never sees half a file; on failure the temporary file is removed and an existing file
// at `path` is left as it was). kInvalidArgument for no column, columns of different lengths, or
// a name that is empty, repeated, or has white space or control characters. When the file cannot
// be written the message names the path and the system's reason: kNotFound when the directory
// does not exist, kPermissionDenied when it may not be written, kResourceExhausted when the disk
// is full, kFailedPrecondition when `path` is a directory, kUnavailable for other I/O errors.
absl::Status WritePlyVertices(const std::string& path, const std::vector<PlyColumn>& columns);

// Writes a whole cloud: float x y z, then float nx ny nz, uchar red green blue, and every scalar
// attribute as a double property of its own name, when present. kInvalidArgument when the cloud
// fails Validate() or an attribute name is not a valid PLY name; otherwise as WritePlyVertices.
absl::Status WritePointCloudPly(const std::string& path, const cloud::PointCloud& cloud);

}  // namespace primesh::io

#endif  // PRIMESH_IO_PLY_WRITER_H_
