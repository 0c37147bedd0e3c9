#include "primesh/io/ply_writer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <set>
#include <span>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "atomic_file.h"
#include "ply_types.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"

namespace primesh::io {
namespace {

using internal::PlyType;

// A column as the body encoder sees it: values of PlyTypeSize(type) bytes, `stride` bytes apart,
// so that a cloud's interleaved positions are written without copying them first.
struct StridedColumn {
  std::string_view name;
  PlyType type;
  const char* data;
  size_t stride;
};

// The body goes out in pieces of about this size: large writes, bounded memory.
constexpr size_t kChunkBytes = size_t{4} << 20;

template <typename T>
constexpr PlyType PlyTypeOf() {
  if constexpr (std::is_same_v<T, uint8_t>) return PlyType::kUint8;
  if constexpr (std::is_same_v<T, int8_t>) return PlyType::kInt8;
  if constexpr (std::is_same_v<T, uint16_t>) return PlyType::kUint16;
  if constexpr (std::is_same_v<T, int16_t>) return PlyType::kInt16;
  if constexpr (std::is_same_v<T, uint32_t>) return PlyType::kUint32;
  if constexpr (std::is_same_v<T, int32_t>) return PlyType::kInt32;
  if constexpr (std::is_same_v<T, float>) return PlyType::kFloat32;
  if constexpr (std::is_same_v<T, double>) return PlyType::kFloat64;
}

absl::Status CheckName(const std::string& path, std::string_view name) {
  const bool printable = std::all_of(name.begin(), name.end(), [](char c) {
    return static_cast<unsigned char>(c) > ' ' && c != '\x7f';
  });
  if (name.empty() || !printable) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the property name '", Absl(name),
                     "' is empty or has white space or control characters, which PLY forbids"));
  }
  return absl::OkStatus();
}

// Copies `n` values of kSize bytes from `src` (`src_stride` apart) to `dst` (`dst_stride` apart)
// in little-endian order. A constant size makes each copy one move.
template <size_t kSize>
void Scatter(const char* src, size_t src_stride, size_t n, char* dst, size_t dst_stride) {
  for (size_t i = 0; i < n; ++i) {
    std::array<char, kSize> value;
    std::memcpy(value.data(), src + i * src_stride, kSize);
    if constexpr (std::endian::native == std::endian::big) std::reverse(value.begin(), value.end());
    std::memcpy(dst + i * dst_stride, value.data(), kSize);
  }
}

void ScatterColumn(const StridedColumn& c, size_t first, size_t n, char* dst, size_t dst_stride) {
  const char* src = c.data + first * c.stride;
  switch (internal::PlyTypeSize(c.type)) {
    case 1:
      return Scatter<1>(src, c.stride, n, dst, dst_stride);
    case 2:
      return Scatter<2>(src, c.stride, n, dst, dst_stride);
    case 4:
      return Scatter<4>(src, c.stride, n, dst, dst_stride);
    case 8:
      return Scatter<8>(src, c.stride, n, dst, dst_stride);
  }
}

absl::Status WriteColumns(const std::string& path, std::span<const StridedColumn> columns,
                          size_t count) {
  if (columns.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": a PLY vertex needs a property"));
  }
  std::set<std::string_view> names;
  std::string header = absl::StrCat("ply\nformat binary_little_endian 1.0\ncomment primesh\n",
                                    "element vertex ", count, "\n");
  size_t row_size = 0;
  for (const StridedColumn& c : columns) {
    PRIMESH_RETURN_IF_ERROR(CheckName(path, c.name));
    if (!names.insert(c.name).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": two properties are named '", Absl(c.name), "'"));
    }
    absl::StrAppend(&header, "property ", Absl(internal::PlyTypeName(c.type)), " ", Absl(c.name),
                    "\n");
    row_size += internal::PlyTypeSize(c.type);
  }
  absl::StrAppend(&header, "end_header\n");

  PRIMESH_ASSIGN_OR_RETURN(internal::AtomicFile file, internal::AtomicFile::Create(path));
  PRIMESH_RETURN_IF_ERROR(file.Append(header));
  const size_t chunk_rows = std::max<size_t>(1, kChunkBytes / row_size);
  std::vector<char> buffer(std::min(chunk_rows, count) * row_size);
  for (size_t first = 0; first < count; first += chunk_rows) {
    const size_t n = std::min(chunk_rows, count - first);
    size_t offset = 0;
    for (const StridedColumn& c : columns) {
      ScatterColumn(c, first, n, buffer.data() + offset, row_size);
      offset += internal::PlyTypeSize(c.type);
    }
    PRIMESH_RETURN_IF_ERROR(file.Append(std::string_view(buffer.data(), n * row_size)));
  }
  return file.Commit();
}

}  // namespace

absl::Status WritePlyVertices(const std::string& path, const std::vector<PlyColumn>& columns) {
  std::vector<StridedColumn> strided;
  size_t count = 0;
  for (const PlyColumn& column : columns) {
    const size_t size = std::visit([](auto values) { return values.size(); }, column.values);
    if (!strided.empty() && size != count) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": column '", column.name, "' has ", size, " values, column '", columns[0].name,
          "' has ", count, "; every column needs one value per vertex"));
    }
    count = size;
    strided.push_back(std::visit(
        [&](auto values) {
          using T = typename decltype(values)::value_type;
          return StridedColumn{column.name, PlyTypeOf<std::remove_cv_t<T>>(),
                               reinterpret_cast<const char*>(values.data()), sizeof(T)};
        },
        column.values));
  }
  return WriteColumns(path, strided, count);
}

absl::Status WritePointCloudPly(const std::string& path, const cloud::PointCloud& cloud) {
  if (const absl::Status s = cloud.Validate(); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
  }
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  static_assert(sizeof(std::array<uint8_t, 3>) == 3);
  std::vector<StridedColumn> columns;
  auto add_triple = [&](std::array<std::string_view, 3> names, PlyType type, const void* data,
                        size_t stride) {
    const size_t size = internal::PlyTypeSize(type);
    for (int k = 0; k < 3; ++k) {
      // An empty cloud's arrays may have no storage: no offset from a null pointer.
      const char* base = static_cast<const char*>(data);
      columns.push_back({names[k], type, base == nullptr ? nullptr : base + k * size, stride});
    }
  };
  add_triple({"x", "y", "z"}, PlyType::kFloat32, cloud.positions.data(), sizeof(Eigen::Vector3f));
  if (cloud.has_normals()) {
    add_triple({"nx", "ny", "nz"}, PlyType::kFloat32, cloud.normals.data(),
               sizeof(Eigen::Vector3f));
  }
  if (cloud.has_colors()) {
    add_triple({"red", "green", "blue"}, PlyType::kUint8, cloud.colors.data(),
               sizeof(std::array<uint8_t, 3>));
  }
  for (const cloud::ScalarAttribute& a : cloud.attributes) {
    columns.push_back({a.name, PlyType::kFloat64, reinterpret_cast<const char*>(a.values.data()),
                       sizeof(double)});
  }
  return WriteColumns(path, columns, cloud.size());
}

}  // namespace primesh::io
