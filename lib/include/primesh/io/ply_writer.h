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
// temporary file renamed over `path` once complete (a reader never sees half a file).
// kInvalidArgument for columns of different lengths or a name that is empty or has white space;
// kInternal/kPermissionDenied-style codes when the file cannot be written.
absl::Status WritePlyVertices(const std::string& path, const std::vector<PlyColumn>& columns);

// Writes a whole cloud: float x y z, then nx ny nz, uchar red green blue, and every scalar
// attribute as a double property of its own name, when present.
absl::Status WritePointCloudPly(const std::string& path, const cloud::PointCloud& cloud);

}  // namespace primesh::io

#endif  // PRIMESH_IO_PLY_WRITER_H_
