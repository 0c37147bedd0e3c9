#include "ply_types.h"

namespace primesh::io::internal {

std::optional<PlyType> ParsePlyType(std::string_view name) {
  struct Spelling {
    std::string_view name;
    PlyType type;
  };
  static constexpr Spelling kSpellings[] = {
      {"char", PlyType::kInt8},       {"uchar", PlyType::kUint8},    {"short", PlyType::kInt16},
      {"ushort", PlyType::kUint16},   {"int", PlyType::kInt32},      {"uint", PlyType::kUint32},
      {"float", PlyType::kFloat32},   {"double", PlyType::kFloat64}, {"int8", PlyType::kInt8},
      {"uint8", PlyType::kUint8},     {"int16", PlyType::kInt16},    {"uint16", PlyType::kUint16},
      {"int32", PlyType::kInt32},     {"uint32", PlyType::kUint32},  {"float32", PlyType::kFloat32},
      {"float64", PlyType::kFloat64},
  };
  for (const Spelling& s : kSpellings) {
    if (s.name == name) return s.type;
  }
  return std::nullopt;
}

std::string_view PlyTypeName(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
      return "char";
    case PlyType::kUint8:
      return "uchar";
    case PlyType::kInt16:
      return "short";
    case PlyType::kUint16:
      return "ushort";
    case PlyType::kInt32:
      return "int";
    case PlyType::kUint32:
      return "uint";
    case PlyType::kFloat32:
      return "float";
    case PlyType::kFloat64:
      return "double";
  }
  return "unknown";
}

}  // namespace primesh::io::internal
