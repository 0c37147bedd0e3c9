// Internal to io: the public header block of a LAS file (ASPRS LAS 1.2–1.4) and the layout of its
// point data record formats 0–10, checked so that the point reader can trust every size in them.
//
//   PRIMESH_ASSIGN_OR_RETURN(LasHeader header, ParseLasHeader(bytes));
//   const LasPointFormat& format = LasPointFormatOf(header.point_format);
//   // point i: bytes.data() + header.point_data_offset + i * header.record_length
#ifndef PRIMESH_IO_LAS_HEADER_H_
#define PRIMESH_IO_LAS_HEADER_H_

#include <cstdint>
#include <string_view>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace primesh::io::internal {

// Where the fields of a point data record format lie, in bytes from the record's start. Formats
// 0–5 share the 20-byte legacy core (3-bit return numbers, 8-bit scan angle rank in degrees);
// 6–10 the 30-byte extended one (4-bit return numbers, 16-bit scan angle in 0.006°, GPS time).
// Waveform packets (4, 5, 9, 10) are not read.
struct LasPointFormat {
  int size;           // bytes of the format's fields; a record may have extra bytes after them
  bool extended;      // formats 6–10
  int gps_time = -1;  // −1: the format has no such field
  int rgb = -1;       // three uint16: red, green, blue
  int nir = -1;       // uint16 near infrared
};

// The layout of point data record format `format`, 0–10.
const LasPointFormat& LasPointFormatOf(int format);

struct LasHeader {
  int version_minor = 2;           // 2, 3 or 4 (version 1.x)
  uint16_t header_size = 0;        // ≥ 227 (1.2), 235 (1.3), 375 (1.4)
  uint32_t point_data_offset = 0;  // ≥ header_size; may lie past the end (checked by the reader)
  int point_format = 0;            // 0–10, without the LAZ compression bits
  uint16_t record_length = 0;      // ≥ LasPointFormatOf(point_format).size
  uint64_t point_count = 0;        // LAS 1.4's 64-bit count, else the legacy 32-bit one
  // A coordinate is the stored integer · scale + offset.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

// Parses the public header block at the start of `bytes`. Errors name the byte offset of the
// fault: kInvalidArgument for a signature other than "LASF", a version other than 1.2–1.4, a
// header size too small for its version, an unknown point format, a record length shorter than
// the format's, a zero or non-finite scale, non-finite offsets, or an offset to point data inside
// the header; kUnimplemented for LAZ-compressed points (bit 7 of the point format id); kDataLoss
// when the file ends inside the header.
absl::StatusOr<LasHeader> ParseLasHeader(std::string_view bytes);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_LAS_HEADER_H_
