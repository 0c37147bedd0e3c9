// PCD bodies: ascii rows, binary records and binary_compressed (LZF) field-major blocks, decoded
// through one table of values so that every encoding maps fields the same way.
#include <lzf.h>

#include <bit>
#include <cmath>
#include <limits>
#include <memory>

#include "absl/strings/str_cat.h"
#include "byte_cursor.h"
#include "cloud_builder.h"
#include "pcd_header.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "primesh/io/read.h"
#include "text_scanning.h"

namespace primesh::io {
namespace {

using internal::PcdData;
using internal::PcdField;
using internal::PcdHeader;

enum class Scalar : uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64
};

Scalar ScalarOf(const PcdField& f) {
  if (f.type == 'F') return f.size == 4 ? Scalar::kFloat32 : Scalar::kFloat64;
  const bool is_signed = f.type == 'I';
  switch (f.size) {
    case 1:
      return is_signed ? Scalar::kInt8 : Scalar::kUint8;
    case 2:
      return is_signed ? Scalar::kInt16 : Scalar::kUint16;
    case 4:
      return is_signed ? Scalar::kInt32 : Scalar::kUint32;
    default:
      return is_signed ? Scalar::kInt64 : Scalar::kUint64;
  }
}

// PCD bodies are written in the writer's byte order, which for every PCL platform is little
// endian. 64-bit integers beyond 2^53 round to the nearest double.
double Load(Scalar scalar, const char* p) {
  constexpr std::endian kLittle = std::endian::little;
  using internal::LoadScalar;
  switch (scalar) {
    case Scalar::kInt8:
      return LoadScalar<int8_t>(p, kLittle);
    case Scalar::kUint8:
      return LoadScalar<uint8_t>(p, kLittle);
    case Scalar::kInt16:
      return LoadScalar<int16_t>(p, kLittle);
    case Scalar::kUint16:
      return LoadScalar<uint16_t>(p, kLittle);
    case Scalar::kInt32:
      return LoadScalar<int32_t>(p, kLittle);
    case Scalar::kUint32:
      return LoadScalar<uint32_t>(p, kLittle);
    case Scalar::kInt64:
      return static_cast<double>(LoadScalar<int64_t>(p, kLittle));
    case Scalar::kUint64:
      return static_cast<double>(LoadScalar<uint64_t>(p, kLittle));
    case Scalar::kFloat32:
      return LoadScalar<float>(p, kLittle);
    case Scalar::kFloat64:
      return LoadScalar<double>(p, kLittle);
  }
  return 0.0;
}

// `d` rounded to float, saturating to ±infinity instead of the undefined out-of-range cast.
float ToFloat(double d) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (d > kMax) return std::numeric_limits<float>::infinity();
  if (d < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(d);
}

// One stored value of a point, and the slots of the CloudBuilder row it fills.
struct Value {
  Scalar scalar;
  int slot;         // −1 for padding, which is read past
  bool packed_rgb;  // fills slots slot … slot + 2 with the red, green and blue of 0x??RRGGBB
  uint64_t offset;  // binary bodies: the byte of point 0's value
  uint64_t stride;  // binary bodies: the bytes from one point's value to the next point's
};

struct Layout {
  std::vector<std::string> row_fields;   // the CloudBuilder's fields
  std::vector<std::string> file_fields;  // ReadResult::attributes: the file's names, in order
  std::vector<Value> values;             // one per stored value, in file order
};

// PCL packs a colour into one 4-byte field, as a float (rgb) or a uint32 (rgba), whose bits are
// 0xAARRGGBB; the colour is its low three bytes either way.
bool IsPackedColor(const PcdField& f) {
  return (f.name == "rgb" || f.name == "rgba") && f.count == 1 && f.size == 4;
}

void PutColor(uint32_t bits, std::span<double> row, int slot) {
  row[slot] = (bits >> 16) & 0xff;
  row[slot + 1] = (bits >> 8) & 0xff;
  row[slot + 2] = bits & 0xff;
}

enum class Arrangement {
  kRows,        // ascii: one row of values per point; offsets unused
  kRecords,     // binary: one record per point, padding included
  kFieldMajor,  // binary_compressed: all points' values of a field, then the next field
};

// `padding_stored`: whether a field-major body holds the padding fields' bytes (PCL's writer
// leaves them out; a body whose size says it kept them is read that way too).
Layout MakeLayout(const PcdHeader& header, Arrangement arrangement, bool padding_stored) {
  Layout layout;
  uint64_t record_offset = 0;  // kRecords: the field's byte within a record
  uint64_t block_offset = 0;   // kFieldMajor: the byte where the field's block begins
  for (const PcdField& f : header.fields) {
    const Scalar scalar = ScalarOf(f);
    const bool packed = IsPackedColor(f);
    if (!f.padding()) layout.file_fields.push_back(f.name);
    for (uint32_t e = 0; e < f.count; ++e) {
      Value v{scalar, -1, packed, 0, 0};
      if (arrangement == Arrangement::kRecords) {
        v.offset = record_offset + static_cast<uint64_t>(e) * f.size;
        v.stride = header.point_size;
      } else if (arrangement == Arrangement::kFieldMajor) {
        v.offset = block_offset + static_cast<uint64_t>(e) * f.size;
        v.stride = f.bytes();
      }
      if (!f.padding()) {
        v.slot = static_cast<int>(layout.row_fields.size());
        if (packed) {
          layout.row_fields.insert(layout.row_fields.end(), {"red", "green", "blue"});
        } else {
          layout.row_fields.push_back(f.count == 1 ? f.name : absl::StrCat(f.name, "_", e));
        }
      }
      // Binary bodies need no entry for padding: its bytes are skipped by the offsets.
      if (v.slot >= 0 || arrangement == Arrangement::kRows) layout.values.push_back(v);
    }
    record_offset += f.bytes();
    if (arrangement == Arrangement::kFieldMajor && (!f.padding() || padding_stored)) {
      block_offset += f.bytes() * header.points;
    }
  }
  return layout;
}

absl::Status DataLoss(std::string_view where, uint64_t position, std::string_view what) {
  return absl::DataLossError(absl::StrCat(Absl(where), " ", position, ": ", Absl(what)));
}

// Binary values are at `data` + offset + point · stride; the caller has checked that the last
// point's values lie inside the body.
absl::Status ReadBinaryValues(const char* data, uint64_t points, const Layout& layout,
                              internal::CloudBuilder& builder) {
  std::vector<double> row(layout.row_fields.size());
  for (uint64_t i = 0; i < points; ++i) {
    for (const Value& v : layout.values) {
      const char* p = data + v.offset + i * v.stride;
      if (v.packed_rgb) {
        PutColor(internal::LoadScalar<uint32_t>(p, std::endian::little), row, v.slot);
      } else {
        row[v.slot] = Load(v.scalar, p);
      }
    }
    PRIMESH_RETURN_IF_ERROR(builder.Add(row));
  }
  return absl::OkStatus();
}

absl::Status ReadAscii(std::string_view bytes, const PcdHeader& header, const Layout& layout,
                       internal::CloudBuilder& builder) {
  const size_t n = layout.values.size();
  // A row of n values takes at least 2n − 1 characters and a line break: checked before
  // reserving, so that a huge POINTS over a short body allocates nothing.
  const uint64_t body = bytes.size() - header.data_offset;
  if (header.points > 0 && header.points > (body + 1) / (2 * n)) {
    return DataLoss("byte", header.data_offset,
                    absl::StrCat("an ascii body of ", body, " bytes cannot hold POINTS ",
                                 header.points, " rows of ", n, " values"));
  }
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(header.points));
  internal::LineScanner lines(bytes, header.data_offset, header.data_line + 1);
  std::vector<double> row(layout.row_fields.size());
  uint64_t rows = 0;
  std::string_view line, word;
  while (lines.Next(line)) {
    internal::FieldScanner words(line);
    if (!words.Next(word)) continue;  // a blank line
    if (rows == header.points) {
      return DataLoss("line", lines.line_number(),
                      absl::StrCat("a row beyond the POINTS ", header.points, " of the header"));
    }
    size_t i = 0;
    do {
      if (i == n) {
        return DataLoss("line", lines.line_number(),
                        absl::StrCat("more than the ", n, " values of a point"));
      }
      const Value& v = layout.values[i];
      double d = 0;
      if (!internal::ParseDouble(word, d)) {
        return DataLoss("line", lines.line_number(),
                        absl::StrCat("value ", i + 1, " ", internal::QuoteForMessage(word),
                                     " is not a number"));
      }
      if (v.slot >= 0) {
        if (v.packed_rgb) {
          // A float colour is written as the float whose bits hold it; an integer one as is.
          uint32_t bits = 0;
          if (v.scalar == Scalar::kFloat32 || v.scalar == Scalar::kFloat64) {
            bits = std::bit_cast<uint32_t>(ToFloat(d));
          } else if (d >= -2147483648.0 && d < 4294967296.0) {
            bits = static_cast<uint32_t>(static_cast<int64_t>(d));
          }
          PutColor(bits, row, v.slot);
        } else {
          // A float field reads as the float the binary encodings would hold.
          row[v.slot] = v.scalar == Scalar::kFloat32 ? ToFloat(d) : d;
        }
      }
      ++i;
    } while (words.Next(word));
    if (i < n) {
      return DataLoss("line", lines.line_number(),
                      absl::StrCat(i, " values; expected the ", n, " values of a point"));
    }
    PRIMESH_RETURN_IF_ERROR(builder.Add(row));
    ++rows;
  }
  if (rows < header.points) {
    return DataLoss(
        "line", lines.line_number() + 1,
        absl::StrCat("the body ends after ", rows, " rows; expected POINTS ", header.points));
  }
  return absl::OkStatus();
}

absl::Status ReadBinary(std::string_view bytes, const PcdHeader& header,
                        internal::CloudBuilder& builder) {
  const uint64_t body = bytes.size() - header.data_offset;
  if (header.points > body / header.point_size) {
    return DataLoss("byte", header.data_offset,
                    absl::StrCat("a binary body of ", body,
                                 " bytes; expected POINTS × point size = ", header.points, " × ",
                                 header.point_size, " bytes"));
  }
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(header.points));
  const Layout layout = MakeLayout(header, Arrangement::kRecords, /*padding_stored=*/false);
  return ReadBinaryValues(bytes.data() + header.data_offset, header.points, layout, builder);
}

// The largest expansion of LZF: a 3-byte back reference copies at most 264 bytes.
constexpr uint64_t kMaxLzfExpansion = 88;

absl::Status ReadCompressed(std::string_view bytes, const PcdHeader& header,
                            internal::CloudBuilder& builder) {
  internal::ByteCursor cursor(bytes, header.data_offset);
  uint32_t compressed = 0, uncompressed = 0;
  if (!cursor.Read(compressed, std::endian::little) ||
      !cursor.Read(uncompressed, std::endian::little)) {
    return DataLoss("byte", header.data_offset,
                    absl::StrCat("expected the 8-byte compressed and uncompressed sizes; the file "
                                 "ends at byte ",
                                 bytes.size()));
  }
  const size_t stream_offset = cursor.offset();
  const char* stream = cursor.Take(compressed);
  if (stream == nullptr) {
    return DataLoss("byte", stream_offset,
                    absl::StrCat("an LZF stream of ", compressed, " bytes; only ",
                                 cursor.remaining(), " remain in the file"));
  }
  // The decompressed size must be that of POINTS points, checked before anything is allocated.
  const uint64_t limit = std::numeric_limits<uint32_t>::max();
  const bool packed_fits = header.points <= limit / header.packed_point_size;
  const bool full_fits = header.points <= limit / header.point_size;
  const bool packed = packed_fits && uncompressed == header.points * header.packed_point_size;
  const bool full = full_fits && uncompressed == header.points * header.point_size;
  if (!packed && !full) {
    return DataLoss("byte", header.data_offset + 4,
                    absl::StrCat("uncompressed size ", uncompressed,
                                 "; expected POINTS × bytes per point = ", header.points, " × ",
                                 header.packed_point_size));
  }
  if (uncompressed > kMaxLzfExpansion * compressed) {
    return DataLoss("byte", stream_offset,
                    absl::StrCat("an LZF stream of ", compressed, " bytes cannot decompress to ",
                                 uncompressed));
  }
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(header.points));
  if (header.points == 0) return absl::OkStatus();
  const Layout layout = MakeLayout(header, Arrangement::kFieldMajor, /*padding_stored=*/!packed);

  // Not value-initialised: the decompressor writes every byte it reports.
  std::unique_ptr<char[]> buffer = std::make_unique_for_overwrite<char[]>(uncompressed);
  const unsigned int size = lzf_decompress(stream, compressed, buffer.get(), uncompressed);
  if (size != uncompressed) {
    return DataLoss("byte", stream_offset,
                    size == 0 ? absl::StrCat("corrupt LZF stream: it does not decompress to the ",
                                             uncompressed, " bytes of its size header")
                              : absl::StrCat("the LZF stream decompresses to ", size,
                                             " bytes; expected ", uncompressed));
  }
  return ReadBinaryValues(buffer.get(), header.points, layout, builder);
}

}  // namespace

absl::StatusOr<ReadResult> ParsePcd(std::string_view bytes, const ReadOptions& options) {
  PRIMESH_ASSIGN_OR_RETURN(const PcdHeader header, internal::ParsePcdHeader(bytes));
  // The rows' layout names the fields for every encoding; the binary ones add their offsets.
  Layout layout = MakeLayout(header, Arrangement::kRows, /*padding_stored=*/false);
  internal::CloudBuilder builder(layout.row_fields, options.max_points);
  if (absl::Status s = builder.CheckFields(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("line ", header.fields_line, ": ", s.message()));
  }
  switch (header.data) {
    case PcdData::kAscii:
      PRIMESH_RETURN_IF_ERROR(ReadAscii(bytes, header, layout, builder));
      break;
    case PcdData::kBinary:
      PRIMESH_RETURN_IF_ERROR(ReadBinary(bytes, header, builder));
      break;
    case PcdData::kBinaryCompressed:
      PRIMESH_RETURN_IF_ERROR(ReadCompressed(bytes, header, builder));
      break;
  }
  ReadResult result =
      std::move(builder).Finish(Format::kPcd, std::string(internal::PcdDataName(header.data)));
  // The builder lists its own fields (red, green, blue for a packed rgb); callers want the file's.
  result.attributes = std::move(layout.file_fields);
  result.cloud.viewpoint = header.viewpoint;
  return result;
}

}  // namespace primesh::io
