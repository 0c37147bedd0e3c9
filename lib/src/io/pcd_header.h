// Internal to io: the header of a PCD file (PCL's Point Cloud Data format, v0.5–0.7), parsed and
// checked up to and including its DATA line, so that the body reader can trust every size in it.
//
//   PRIMESH_ASSIGN_OR_RETURN(PcdHeader header, ParsePcdHeader(bytes));
//   // header.fields[i]: name, size, type, count; the body starts at header.data_offset.
#ifndef PRIMESH_IO_PCD_HEADER_H_
#define PRIMESH_IO_PCD_HEADER_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"

namespace primesh::io::internal {

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

// "ascii", "binary" or "binary_compressed", as the DATA line spells it.
std::string_view PcdDataName(PcdData data);

struct PcdField {
  std::string name;    // "_" marks padding, which holds no value
  int size = 4;        // bytes of one element: 1, 2, 4 or 8 (4 or 8 for 'F')
  char type = 'F';     // 'F' floating point, 'I' signed or 'U' unsigned integer
  uint32_t count = 1;  // elements of the field (33 for an FPFH histogram)

  bool padding() const { return name == "_"; }
  uint64_t bytes() const { return static_cast<uint64_t>(size) * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  uint64_t width = 0;
  uint64_t height = 1;  // > 1 for an organised cloud (a range image), which holds NaN points
  uint64_t points = 0;  // width · height, checked
  std::optional<cloud::Viewpoint> viewpoint;  // set only when the header has a VIEWPOINT line
  PcdData data = PcdData::kAscii;
  size_t data_offset = 0;  // the byte after the DATA line's terminator: where the body starts
  uint64_t data_line = 0;  // 1-based line numbers, for messages
  uint64_t fields_line = 0;
  // Bytes of one point in a "binary" body (padding included) and of its values in the
  // decompressed "binary_compressed" body, from which PCL leaves padding out.
  uint64_t point_size = 0;
  uint64_t packed_point_size = 0;
  uint64_t values_per_point = 0;  // elements of all fields, padding included (an ascii row)
};

// A point of more values than this is refused (no real descriptor comes near it): it bounds the
// memory a few header bytes can make the reader spend on per-value bookkeeping.
inline constexpr uint64_t kMaxPcdValuesPerPoint = 1 << 16;

// Parses the header lines of `bytes` up to DATA. '#' lines are comments; COUNT is optional
// (default 1), as are SIZE and TYPE (default 4 and F, as in v0.5 files), HEIGHT (default 1),
// WIDTH (default POINTS) and POINTS (default WIDTH · HEIGHT); FIELDS may be spelt COLUMNS (v0.5).
// kInvalidArgument naming the header line and what was expected there: an unknown keyword, a
// missing FIELDS or DATA, a SIZE/TYPE/COUNT list whose length differs from FIELDS', a bad SIZE/TYPE
// pair, WIDTH · HEIGHT ≠ POINTS, a VERSION outside 0.5–0.7, an unknown DATA encoding.
absl::StatusOr<PcdHeader> ParsePcdHeader(std::string_view bytes);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_PCD_HEADER_H_
