// Internal to io: the PLY scalar types, shared by the reader and the writer: their names (both
// the original "uchar" and the sized "uint8" spellings), sizes and conversion to double.
#ifndef PRIMESH_IO_PLY_TYPES_H_
#define PRIMESH_IO_PLY_TYPES_H_

#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "byte_cursor.h"

namespace primesh::io::internal {

enum class PlyType : uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

// The type a header names: char uchar short ushort int uint float double, or int8 uint8 int16
// uint16 int32 uint32 float32 float64; nullopt for anything else.
std::optional<PlyType> ParsePlyType(std::string_view name);

// The original spelling ("uchar", "float", …), which every PLY reader knows.
std::string_view PlyTypeName(PlyType type);

// The accepted spellings, for error messages.
inline constexpr std::string_view kPlyTypeNames =
    "char, uchar, short, ushort, int, uint, float, double, int8, uint8, int16, uint16, int32, "
    "uint32, float32 or float64";

inline size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

inline bool IsPlyInteger(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

// The value of type `type` stored at `p` in byte order `order`; every PLY type is exact in a
// double. The caller guarantees PlyTypeSize(type) readable bytes.
inline double LoadPlyScalar(PlyType type, const char* p, std::endian order) {
  switch (type) {
    case PlyType::kInt8:
      return LoadScalar<int8_t>(p, order);
    case PlyType::kUint8:
      return LoadScalar<uint8_t>(p, order);
    case PlyType::kInt16:
      return LoadScalar<int16_t>(p, order);
    case PlyType::kUint16:
      return LoadScalar<uint16_t>(p, order);
    case PlyType::kInt32:
      return LoadScalar<int32_t>(p, order);
    case PlyType::kUint32:
      return LoadScalar<uint32_t>(p, order);
    case PlyType::kFloat32:
      return LoadScalar<float>(p, order);
    case PlyType::kFloat64:
      return LoadScalar<double>(p, order);
  }
  return 0.0;
}

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_PLY_TYPES_H_
