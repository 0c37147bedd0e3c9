// Internal to io: the header of a PLY file, parsed into its encoding and element declarations,
// with where the body begins. Any element, property order and scalar type is accepted; which
// element holds the points is the reader's business.
//
//   PRIMESH_ASSIGN_OR_RETURN(PlyHeader header, ParsePlyHeader(bytes));
//   for (const PlyElement& e : header.elements) { ... e.count rows of e.properties ... }
#ifndef PRIMESH_IO_PLY_HEADER_H_
#define PRIMESH_IO_PLY_HEADER_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ply_types.h"

namespace primesh::io::internal {

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;   // of the value, or of each list item
  std::optional<PlyType> list_count;  // set for `property list <count type> <item type> name`
  bool is_list() const { return list_count.has_value(); }
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  uint64_t line = 0;  // of its `element` line, for messages

  bool has_lists() const;
  // The binary size of a row with every list empty: the exact size when there are no lists, a
  // lower bound otherwise.
  size_t min_row_size() const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::string encoding_name;  // "ascii", "binary_little_endian" or "binary_big_endian"
  std::vector<PlyElement> elements;
  size_t body_offset = 0;  // the byte after the `end_header` line
  uint64_t body_line = 0;  // the number of the line that begins there
};

// Parses the header at the start of `bytes`. kInvalidArgument naming the header line and what was
// expected there: a missing 'ply' magic (an empty input included), a missing or unknown format, a
// property outside an element, an unknown type, a list whose count type is not an integer, a
// count that is not a non-negative integer, an unknown keyword, or no `end_header` line.
// `comment` and `obj_info` lines and blank lines are ignored; CRLF line ends are accepted.
absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_PLY_HEADER_H_
