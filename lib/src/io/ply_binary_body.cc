#include <algorithm>
#include <bit>
#include <vector>

#include "absl/strings/str_cat.h"
#include "byte_cursor.h"
#include "ply_body.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"

namespace primesh::io::internal {
namespace {

std::string RowsName(const PlyElement& e) {
  return e.name == "vertex" ? std::string("vertices") : absl::StrCat("'", e.name, "' elements");
}

absl::Status Truncated(std::string_view bytes, uint64_t rows_read, const PlyElement& e) {
  return absl::DataLossError(absl::StrCat("byte ", bytes.size(), ": the body ends after ",
                                          rows_read, " of ", e.count, " ", RowsName(e)));
}

// Reads row `row` of an element that has lists at the cursor, storing its scalar values in
// `values` (unless null) in property order and moving past its lists.
absl::Status ReadVariableRow(std::string_view bytes, const PlyElement& e, uint64_t row,
                             std::endian order, ByteCursor& cursor, double* values) {
  for (const PlyProperty& p : e.properties) {
    if (!p.is_list()) {
      const char* q = cursor.Take(PlyTypeSize(p.type));
      if (q == nullptr) return Truncated(bytes, row, e);
      if (values != nullptr) *values++ = LoadPlyScalar(p.type, q, order);
      continue;
    }
    const size_t at = cursor.offset();
    const char* q = cursor.Take(PlyTypeSize(*p.list_count));
    if (q == nullptr) return Truncated(bytes, row, e);
    const double length = LoadPlyScalar(*p.list_count, q, order);
    if (length < 0) {
      return absl::DataLossError(absl::StrCat("byte ", at, ": list '", p.name, "' of ",
                                              Absl(e.name), " ", row, " has the negative length ",
                                              length));
    }
    // At most 2^32 − 1 items of 8 bytes: no overflow in 64 bits.
    if (!cursor.Skip(static_cast<uint64_t>(length) * PlyTypeSize(p.type))) {
      return Truncated(bytes, row, e);
    }
  }
  return absl::OkStatus();
}

absl::Status SkipElement(std::string_view bytes, const PlyElement& e, std::endian order,
                         ByteCursor& cursor) {
  if (!e.has_lists()) {
    const size_t row_size = e.min_row_size();
    if (row_size == 0) return absl::OkStatus();
    if (e.count > cursor.remaining() / row_size) {
      return Truncated(bytes, cursor.remaining() / row_size, e);
    }
    cursor.Skip(e.count * row_size);
    return absl::OkStatus();
  }
  // Each row takes at least one byte (its first list count), so this ends within the bytes.
  for (uint64_t row = 0; row < e.count; ++row) {
    PRIMESH_RETURN_IF_ERROR(ReadVariableRow(bytes, e, row, order, cursor, nullptr));
  }
  return absl::OkStatus();
}

absl::Status ReadFixedVertices(std::string_view bytes, const PlyElement& e, std::endian order,
                               ByteCursor& cursor, CloudBuilder& builder) {
  const size_t row_size = e.min_row_size();
  if (e.count > cursor.remaining() / row_size) {
    return Truncated(bytes, cursor.remaining() / row_size, e);
  }
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(e.count));
  const char* rows = cursor.Take(e.count * row_size);
  std::vector<PlyType> types;
  std::vector<size_t> offsets;
  size_t offset = 0;
  for (const PlyProperty& p : e.properties) {
    types.push_back(p.type);
    offsets.push_back(offset);
    offset += PlyTypeSize(p.type);
  }
  std::vector<double> values(types.size());
  for (uint64_t row = 0; row < e.count; ++row) {
    const char* p = rows + row * row_size;
    for (size_t j = 0; j < types.size(); ++j) {
      values[j] = LoadPlyScalar(types[j], p + offsets[j], order);
    }
    PRIMESH_RETURN_IF_ERROR(builder.Add(values));
  }
  return absl::OkStatus();
}

absl::Status ReadVariableVertices(std::string_view bytes, const PlyElement& e, std::endian order,
                                  ByteCursor& cursor, CloudBuilder& builder) {
  PRIMESH_RETURN_IF_ERROR(
      builder.Reserve(std::min<uint64_t>(e.count, cursor.remaining() / e.min_row_size())));
  std::vector<double> values(builder.fields().size());
  for (uint64_t row = 0; row < e.count; ++row) {
    PRIMESH_RETURN_IF_ERROR(ReadVariableRow(bytes, e, row, order, cursor, values.data()));
    PRIMESH_RETURN_IF_ERROR(builder.Add(values));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ReadPlyBinaryBody(std::string_view bytes, const PlyHeader& header, size_t vertex,
                               CloudBuilder& builder) {
  const std::endian order =
      header.encoding == PlyEncoding::kBinaryBigEndian ? std::endian::big : std::endian::little;
  ByteCursor cursor(bytes, header.body_offset);
  for (size_t i = 0; i < header.elements.size(); ++i) {
    const PlyElement& e = header.elements[i];
    if (i != vertex) {
      PRIMESH_RETURN_IF_ERROR(SkipElement(bytes, e, order, cursor));
    } else if (e.has_lists()) {
      PRIMESH_RETURN_IF_ERROR(ReadVariableVertices(bytes, e, order, cursor, builder));
    } else {
      PRIMESH_RETURN_IF_ERROR(ReadFixedVertices(bytes, e, order, cursor, builder));
    }
  }
  return absl::OkStatus();
}

}  // namespace primesh::io::internal
