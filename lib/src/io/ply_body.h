// Internal to io: the body of a PLY file whose header is parsed. The scalar properties of the
// element at index `vertex` go to the builder, whose fields are those properties in order (lists
// are skipped); every other element is skipped but must be complete, since a file that ends
// early is corrupt even if its points are all there.
//
// The caller has checked the vertex count against max_points; these check it against the bytes
// left before reserving, so that a header claiming billions of points allocates nothing.
#ifndef PRIMESH_IO_PLY_BODY_H_
#define PRIMESH_IO_PLY_BODY_H_

#include <cstddef>
#include <string_view>

#include "absl/status/status.h"
#include "cloud_builder.h"
#include "ply_header.h"

namespace primesh::io::internal {

// kDataLoss "byte <offset>: …" when the body ends early or a list length is negative.
absl::Status ReadPlyBinaryBody(std::string_view bytes, const PlyHeader& header, size_t vertex,
                               CloudBuilder& builder);

// One row per line (blank lines skipped). kDataLoss "line <n>: …" when the body ends early or a
// vertex line has the wrong number of values; "line <n>, column <c>: …" for a value that is not
// a number or a list length that is not a non-negative integer.
absl::Status ReadPlyAsciiBody(std::string_view bytes, const PlyHeader& header, size_t vertex,
                              CloudBuilder& builder);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_PLY_BODY_H_
