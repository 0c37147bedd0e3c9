#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cloud_builder.h"
#include "ply_body.h"
#include "ply_header.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "primesh/io/read.h"

namespace primesh::io {

absl::StatusOr<ReadResult> ParsePly(std::string_view bytes, const ReadOptions& options) {
  using internal::PlyEncoding;
  PRIMESH_ASSIGN_OR_RETURN(const internal::PlyHeader header, internal::ParsePlyHeader(bytes));

  std::optional<size_t> vertex;
  for (size_t i = 0; i < header.elements.size(); ++i) {
    if (header.elements[i].name != "vertex") continue;
    if (vertex) {
      return absl::InvalidArgumentError(absl::StrCat(
          "line ", header.elements[i].line, ": expected one 'vertex' element, found a second"));
    }
    vertex = i;
  }
  if (!vertex) {
    return absl::InvalidArgumentError(absl::StrCat("line ", header.body_line - 1,
                                                   ": expected a 'vertex' element in the header, "
                                                   "found ",
                                                   header.elements.size(), " other elements"));
  }
  const internal::PlyElement& vertices = header.elements[*vertex];

  std::vector<std::string> fields;
  for (const internal::PlyProperty& p : vertices.properties) {
    if (!p.is_list()) fields.push_back(p.name);
  }
  internal::CloudBuilder builder(std::move(fields), options.max_points);
  if (const absl::Status s = builder.CheckFields(); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("line ", vertices.line, ": element 'vertex': ", s.message()));
  }
  // Fails on the header's count alone, before a byte of the body is read.
  if (vertices.count > options.max_points) {
    PRIMESH_RETURN_IF_ERROR(builder.Reserve(vertices.count));
  }

  if (header.encoding == PlyEncoding::kAscii) {
    PRIMESH_RETURN_IF_ERROR(internal::ReadPlyAsciiBody(bytes, header, *vertex, builder));
  } else {
    PRIMESH_RETURN_IF_ERROR(internal::ReadPlyBinaryBody(bytes, header, *vertex, builder));
  }
  return std::move(builder).Finish(Format::kPly, header.encoding_name);
}

}  // namespace primesh::io
