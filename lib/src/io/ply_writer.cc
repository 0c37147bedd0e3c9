#include "primesh/io/ply_writer.h"

namespace primesh::io {

// Placeholder until the writer lands (being written in this session).
absl::Status WritePlyVertices(const std::string&, const std::vector<PlyColumn>&) {
  return absl::UnimplementedError("WritePlyVertices: not yet written");
}

absl::Status WritePointCloudPly(const std::string&, const cloud::PointCloud&) {
  return absl::UnimplementedError("WritePointCloudPly: not yet written");
}

}  // namespace primesh::io
