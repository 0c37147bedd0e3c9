#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ply_body.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "text_scanning.h"

namespace primesh::io::internal {
namespace {

std::string RowsName(const PlyElement& e) {
  return e.name == "vertex" ? std::string("vertices") : absl::StrCat("'", e.name, "' elements");
}

absl::Status WrongCount(uint64_t line, uint64_t expected, uint64_t found) {
  return absl::DataLossError(
      absl::StrCat("line ", line, ": expected ", expected, " numbers, found ", found));
}

absl::Status NotANumber(uint64_t line, int column, std::string_view field) {
  return absl::DataLossError(absl::StrCat("line ", line, ", column ", column, ": ",
                                          QuoteForMessage(field), " is not a number"));
}

// A float property printed in decimal ("0.1") stands for the float nearest to it, which a binary
// file would hold: rounding gives both encodings the same values.
double RoundToFloat(double v) {
  return std::abs(v) <= std::numeric_limits<float>::max() ? static_cast<float>(v) : v;
}

// Parses one vertex line, storing its scalar values in `values` in property order. List items
// are checked to be numbers and dropped.
absl::Status ParseRow(const PlyElement& e, std::string_view text, uint64_t line, double* values) {
  FieldScanner fields(text);
  std::string_view field;
  // One field per property plus the items of the lists read so far: exact when the line is
  // short inside or before the last list, and for every line of an element without lists.
  uint64_t expected = e.properties.size();
  for (const PlyProperty& p : e.properties) {
    if (!fields.Next(field)) return WrongCount(line, expected, fields.column());
    double v;
    if (!ParseDouble(field, v)) return NotANumber(line, fields.column(), field);
    if (!p.is_list()) {
      *values++ = p.type == PlyType::kFloat32 ? RoundToFloat(v) : v;
      continue;
    }
    if (!(v >= 0 && v <= 0x1p32 && v == std::floor(v))) {
      return absl::DataLossError(absl::StrCat("line ", line, ", column ", fields.column(), ": ",
                                              QuoteForMessage(field),
                                              " is not a list length (a non-negative integer)"));
    }
    const uint64_t length = static_cast<uint64_t>(v);
    expected += length;
    for (uint64_t k = 0; k < length; ++k) {
      if (!fields.Next(field)) return WrongCount(line, expected, fields.column());
      if (!ParseDouble(field, v)) return NotANumber(line, fields.column(), field);
    }
  }
  if (fields.Next(field)) return WrongCount(line, expected, expected + 1 + fields.CountRest());
  return absl::OkStatus();
}

// The next line that is not blank; false at the end of the bytes.
bool NextRowLine(LineScanner& lines, std::string_view& line) {
  while (lines.Next(line)) {
    if (!StripBlanks(line).empty()) return true;
  }
  return false;
}

}  // namespace

absl::Status ReadPlyAsciiBody(std::string_view bytes, const PlyHeader& header, size_t vertex,
                              CloudBuilder& builder) {
  LineScanner lines(bytes, header.body_offset, header.body_line);
  std::string_view line;
  for (size_t i = 0; i < header.elements.size(); ++i) {
    const PlyElement& e = header.elements[i];
    if (e.properties.empty()) continue;  // its rows hold nothing, not even a line
    std::vector<double> values;
    if (i == vertex) {
      // Each value takes at least a digit and a separator.
      const uint64_t fits = (bytes.size() - lines.offset() + 1) / (2 * e.properties.size());
      PRIMESH_RETURN_IF_ERROR(builder.Reserve(std::min(e.count, fits)));
      values.resize(builder.fields().size());
    }
    for (uint64_t row = 0; row < e.count; ++row) {
      if (!NextRowLine(lines, line)) {
        return absl::DataLossError(absl::StrCat("line ", lines.line_number(),
                                                ": the body ends after ", row, " of ", e.count, " ",
                                                RowsName(e)));
      }
      if (i != vertex) continue;
      PRIMESH_RETURN_IF_ERROR(ParseRow(e, line, lines.line_number(), values.data()));
      PRIMESH_RETURN_IF_ERROR(builder.Add(values));
    }
  }
  return absl::OkStatus();
}

}  // namespace primesh::io::internal
