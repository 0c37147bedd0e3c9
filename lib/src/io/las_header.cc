#include "las_header.h"

#include <array>
#include <bit>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "byte_cursor.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"

namespace primesh::io::internal {
namespace {

// Byte offsets in the public header block (LAS 1.4 R15, table 3).
constexpr size_t kVersionMajor = 24;
constexpr size_t kVersionMinor = 25;
constexpr size_t kHeaderSize = 94;
constexpr size_t kPointDataOffset = 96;
constexpr size_t kPointFormat = 104;
constexpr size_t kRecordLength = 105;
constexpr size_t kLegacyPointCount = 107;
constexpr size_t kScale = 131;
constexpr size_t kOffset = 155;
constexpr size_t kPointCount = 247;  // LAS 1.4

constexpr size_t kHeaderSize12 = 227;
constexpr size_t kHeaderSize13 = 235;
constexpr size_t kHeaderSize14 = 375;

template <typename T>
T At(std::string_view bytes, size_t offset) {
  return LoadScalar<T>(bytes.data() + offset, std::endian::little);
}

absl::Status ByteError(size_t offset, std::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("byte ", offset, ": ", Absl(what)));
}

absl::Status CheckLength(std::string_view bytes, size_t needed, std::string_view what) {
  if (bytes.size() >= needed) return absl::OkStatus();
  return absl::DataLossError(absl::StrCat("byte ", bytes.size(), ": the file ends inside the ",
                                          needed, "-byte ", Absl(what)));
}

}  // namespace

const LasPointFormat& LasPointFormatOf(int format) {
  // LAS 1.4 R15, tables 7–17.
  static constexpr std::array<LasPointFormat, 11> kFormats = {{
      {20, false},
      {28, false, 20},
      {26, false, -1, 20},
      {34, false, 20, 28},
      {57, false, 20},
      {63, false, 20, 28},
      {30, true, 22},
      {36, true, 22, 30},
      {38, true, 22, 30, 36},
      {59, true, 22},
      {67, true, 22, 30, 36},
  }};
  return kFormats[static_cast<size_t>(format) < kFormats.size() ? format : 0];
}

absl::StatusOr<LasHeader> ParseLasHeader(std::string_view bytes) {
  if (bytes.substr(0, 4) != "LASF") {
    return ByteError(0, "expected the LAS signature 'LASF'");
  }
  PRIMESH_RETURN_IF_ERROR(CheckLength(bytes, kHeaderSize12, "public header block"));
  LasHeader header;
  // LASzip marks compressed points by setting bit 7 (and, in old versions, bit 6) of the format.
  const uint8_t format_id = At<uint8_t>(bytes, kPointFormat);
  if (format_id & 0x80) {
    return absl::UnimplementedError(absl::StrCat(
        "byte ", kPointFormat, ": point data format ", int{format_id},
        " has the LAZ compression bit set; LAZ is not supported, decompress it to LAS first (e.g. "
        "with laszip)"));
  }
  const int major = At<uint8_t>(bytes, kVersionMajor);
  header.version_minor = At<uint8_t>(bytes, kVersionMinor);
  if (major != 1 || header.version_minor < 2 || header.version_minor > 4) {
    return ByteError(kVersionMajor,
                     absl::StrCat("unsupported LAS version ", major, ".", header.version_minor,
                                  "; expected 1.2, 1.3 or 1.4"));
  }
  const size_t min_header = header.version_minor == 2   ? kHeaderSize12
                            : header.version_minor == 3 ? kHeaderSize13
                                                        : kHeaderSize14;
  header.header_size = At<uint16_t>(bytes, kHeaderSize);
  if (header.header_size < min_header) {
    return ByteError(kHeaderSize,
                     absl::StrCat("header size ", header.header_size, "; LAS 1.",
                                  header.version_minor, " has at least ", min_header, " bytes"));
  }
  PRIMESH_RETURN_IF_ERROR(CheckLength(bytes, min_header, "public header block"));

  header.point_format = format_id & 0x3f;
  if (header.point_format > 10) {
    return ByteError(kPointFormat, absl::StrCat("unknown point data format ", header.point_format,
                                                "; expected 0 to 10"));
  }
  const LasPointFormat& format = LasPointFormatOf(header.point_format);
  header.record_length = At<uint16_t>(bytes, kRecordLength);
  if (header.record_length < format.size) {
    return ByteError(kRecordLength, absl::StrCat("point data record length ", header.record_length,
                                                 "; point format ", header.point_format, " has ",
                                                 format.size, " bytes"));
  }
  header.point_data_offset = At<uint32_t>(bytes, kPointDataOffset);
  if (header.point_data_offset < header.header_size) {
    return ByteError(kPointDataOffset,
                     absl::StrCat("offset to point data ", header.point_data_offset,
                                  " lies inside the ", header.header_size, "-byte header"));
  }
  for (int a = 0; a < 3; ++a) {
    header.scale[a] = At<double>(bytes, kScale + 8 * a);
    header.offset[a] = At<double>(bytes, kOffset + 8 * a);
    if (!std::isfinite(header.scale[a]) || header.scale[a] == 0) {
      return ByteError(kScale + 8 * a, absl::StrCat("scale factor ", header.scale[a], " of ",
                                                    std::string(1, "XYZ"[a]),
                                                    "; expected a finite non-zero number"));
    }
    if (!std::isfinite(header.offset[a])) {
      return ByteError(kOffset + 8 * a,
                       absl::StrCat("offset ", header.offset[a], " of ", std::string(1, "XYZ"[a]),
                                    "; expected a finite number"));
    }
  }
  header.point_count = At<uint32_t>(bytes, kLegacyPointCount);
  if (header.version_minor >= 4) {
    // The legacy count is 0 for formats 6–10 and for more than 2³² points; writers that fill only
    // the legacy count are read by it.
    const uint64_t count = At<uint64_t>(bytes, kPointCount);
    if (count != 0) header.point_count = count;
  }
  return header;
}

}  // namespace primesh::io::internal
