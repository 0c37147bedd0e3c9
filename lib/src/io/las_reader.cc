// LAS point records: integer coordinates scaled and offset to the file's units, the per-point
// scanner fields kept as attributes, 16-bit colours brought to 8 bits.
#include <algorithm>
#include <array>
#include <bit>

#include "absl/strings/str_cat.h"
#include "byte_cursor.h"
#include "cloud_builder.h"
#include "las_header.h"
#include "primesh/core/status_macros.h"
#include "primesh/io/read.h"

namespace primesh::io {
namespace {

using internal::LasHeader;
using internal::LasPointFormat;
using internal::LoadScalar;

template <typename T>
T At(const char* record, int offset) {
  return LoadScalar<T>(record + offset, std::endian::little);
}

// The CloudBuilder row of a point, in this order; the optional fields follow when the format has
// them.
enum Slot {
  kX,
  kY,
  kZ,
  kIntensity,
  kReturnNumber,
  kNumberOfReturns,
  kClassification,
  kScanAngle,
  kUserData,
  kPointSourceId,
  kCoreSlots
};

std::vector<std::string> RowFields(const LasPointFormat& format) {
  std::vector<std::string> fields = {"x",
                                     "y",
                                     "z",
                                     "intensity",
                                     "return_number",
                                     "number_of_returns",
                                     "classification",
                                     "scan_angle",
                                     "user_data",
                                     "point_source_id"};
  if (format.gps_time >= 0) fields.push_back("gps_time");
  if (format.rgb >= 0) fields.insert(fields.end(), {"red", "green", "blue"});
  if (format.nir >= 0) fields.push_back("nir");
  return fields;
}

// LAS colours are 16-bit, but many writers store 8-bit values unscaled: the colours are brought
// to 8 bits only when some value needs more.
int ColorShift(const char* points, uint64_t count, uint16_t record_length, int rgb) {
  uint16_t max = 0;
  for (uint64_t i = 0; i < count && max <= 255; ++i) {
    const char* record = points + i * record_length;
    max = std::max({max, At<uint16_t>(record, rgb), At<uint16_t>(record, rgb + 2),
                    At<uint16_t>(record, rgb + 4)});
  }
  return max > 255 ? 8 : 0;
}

}  // namespace

absl::StatusOr<ReadResult> ParseLas(std::string_view bytes, const ReadOptions& options) {
  PRIMESH_ASSIGN_OR_RETURN(const LasHeader header, internal::ParseLasHeader(bytes));
  const LasPointFormat& format = internal::LasPointFormatOf(header.point_format);
  if (header.point_data_offset > bytes.size()) {
    return absl::DataLossError(absl::StrCat("byte 96: the point data starts at byte ",
                                            header.point_data_offset, ", past the end of the ",
                                            bytes.size(), "-byte file"));
  }
  // Checked before reserving, so that a huge count in a short file allocates nothing.
  const uint64_t available = bytes.size() - header.point_data_offset;
  if (header.point_count > available / header.record_length) {
    return absl::DataLossError(absl::StrCat(
        "byte ", header.point_data_offset, ": ", header.point_count, " points of ",
        header.record_length, " bytes run past the end of the file; ", available, " bytes remain"));
  }

  internal::CloudBuilder builder(RowFields(format), options.max_points);
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(header.point_count));
  const char* points = bytes.data() + header.point_data_offset;
  const int color_shift =
      format.rgb >= 0 ? ColorShift(points, header.point_count, header.record_length, format.rgb)
                      : 0;
  std::vector<double> row(builder.fields().size());
  for (uint64_t i = 0; i < header.point_count; ++i) {
    const char* record = points + i * header.record_length;
    for (int a = 0; a < 3; ++a) {
      row[kX + a] = At<int32_t>(record, 4 * a) * header.scale[a] + header.offset[a];
    }
    row[kIntensity] = At<uint16_t>(record, 12);
    const uint8_t returns = At<uint8_t>(record, 14);
    if (format.extended) {
      row[kReturnNumber] = returns & 0x0f;
      row[kNumberOfReturns] = returns >> 4;
      row[kClassification] = At<uint8_t>(record, 16);
      row[kUserData] = At<uint8_t>(record, 17);
      row[kScanAngle] = At<int16_t>(record, 18) * 0.006;  // degrees, as the legacy rank
      row[kPointSourceId] = At<uint16_t>(record, 20);
    } else {
      row[kReturnNumber] = returns & 0x07;
      row[kNumberOfReturns] = (returns >> 3) & 0x07;
      row[kClassification] = At<uint8_t>(record, 15) & 0x1f;  // the upper bits are flags
      row[kScanAngle] = At<int8_t>(record, 16);
      row[kUserData] = At<uint8_t>(record, 17);
      row[kPointSourceId] = At<uint16_t>(record, 18);
    }
    int slot = kCoreSlots;
    if (format.gps_time >= 0) row[slot++] = At<double>(record, format.gps_time);
    if (format.rgb >= 0) {
      for (int c = 0; c < 3; ++c) {
        row[slot++] = At<uint16_t>(record, format.rgb + 2 * c) >> color_shift;
      }
    }
    if (format.nir >= 0) row[slot++] = At<uint16_t>(record, format.nir);
    PRIMESH_RETURN_IF_ERROR(builder.Add(row));
  }
  return std::move(builder).Finish(
      Format::kLas, absl::StrCat("las1.", header.version_minor, "/format", header.point_format));
}

}  // namespace primesh::io
