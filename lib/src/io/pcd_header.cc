#include "pcd_header.h"

#include <array>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "text_scanning.h"

namespace primesh::io::internal {
namespace {

constexpr std::string_view kKeywords =
    "VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA";

// One header line: its number and the values after its keyword.
struct Line {
  uint64_t number = 0;
  std::vector<std::string_view> values;
};

absl::Status LineError(uint64_t line, std::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("line ", line, ": ", Absl(what)));
}

// The blank-separated words of `s`; stops after `limit` words so that a huge line of junk cannot
// make a huge vector (the caller rejects a line of more words than it allows).
std::vector<std::string_view> SplitWords(std::string_view s, size_t limit) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size() && words.size() < limit) {
    while (i < s.size() && IsBlank(s[i])) ++i;
    const size_t begin = i;
    while (i < s.size() && !IsBlank(s[i])) ++i;
    if (i > begin) words.push_back(s.substr(begin, i - begin));
  }
  return words;
}

absl::StatusOr<uint64_t> ParseCount(const Line& line, std::string_view keyword) {
  uint64_t value = 0;
  if (line.values.size() != 1) {
    return LineError(line.number,
                     absl::StrCat(Absl(keyword), " takes one value; found ", line.values.size()));
  }
  if (!ParseUint64(line.values[0], value)) {
    return LineError(line.number, absl::StrCat(Absl(keyword), " ", QuoteForMessage(line.values[0]),
                                               "; expected a non-negative integer"));
  }
  return value;
}

// kInvalidArgument unless `line` (SIZE, TYPE or COUNT) has one value per field.
absl::Status CheckListLength(const Line& line, std::string_view keyword, const Line& fields) {
  if (line.values.size() == fields.values.size()) return absl::OkStatus();
  return LineError(line.number,
                   absl::StrCat(Absl(keyword), " lists ", line.values.size(),
                                " values but FIELDS (line ", fields.number, ") lists ",
                                fields.values.size(), " fields; expected one per field"));
}

absl::Status ParseSizes(const Line& line, const Line& fields, std::vector<PcdField>& out) {
  PRIMESH_RETURN_IF_ERROR(CheckListLength(line, "SIZE", fields));
  for (size_t i = 0; i < out.size(); ++i) {
    uint64_t size = 0;
    if (!ParseUint64(line.values[i], size) || (size != 1 && size != 2 && size != 4 && size != 8)) {
      return LineError(line.number,
                       absl::StrCat("SIZE ", QuoteForMessage(line.values[i]), " of field '",
                                    out[i].name, "'; expected 1, 2, 4 or 8 bytes"));
    }
    out[i].size = static_cast<int>(size);
  }
  return absl::OkStatus();
}

absl::Status ParseTypes(const Line& line, const Line& fields, std::vector<PcdField>& out) {
  PRIMESH_RETURN_IF_ERROR(CheckListLength(line, "TYPE", fields));
  for (size_t i = 0; i < out.size(); ++i) {
    const std::string_view t = line.values[i];
    if (t.size() != 1 || (t[0] != 'F' && t[0] != 'I' && t[0] != 'U')) {
      return LineError(line.number, absl::StrCat("TYPE ", QuoteForMessage(t), " of field '",
                                                 out[i].name, "'; expected F, I or U"));
    }
    out[i].type = t[0];
  }
  return absl::OkStatus();
}

absl::Status ParseCounts(const Line& line, const Line& fields, std::vector<PcdField>& out) {
  PRIMESH_RETURN_IF_ERROR(CheckListLength(line, "COUNT", fields));
  for (size_t i = 0; i < out.size(); ++i) {
    uint64_t count = 0;
    if (!ParseUint64(line.values[i], count) || count == 0 || count > kMaxPcdValuesPerPoint) {
      return LineError(
          line.number,
          absl::StrCat("COUNT ", QuoteForMessage(line.values[i]), " of field '", out[i].name,
                       "'; expected an integer from 1 to ", kMaxPcdValuesPerPoint));
    }
    out[i].count = static_cast<uint32_t>(count);
  }
  return absl::OkStatus();
}

absl::StatusOr<cloud::Viewpoint> ParseViewpoint(const Line& line) {
  std::array<double, 7> v;
  bool ok = line.values.size() == v.size();
  for (size_t i = 0; ok && i < v.size(); ++i) {
    ok = ParseDouble(line.values[i], v[i]) && std::isfinite(v[i]);
  }
  if (!ok) {
    return LineError(line.number,
                     "VIEWPOINT takes 7 finite numbers: the origin tx ty tz and the orientation "
                     "quaternion qw qx qy qz");
  }
  cloud::Viewpoint viewpoint;
  viewpoint.origin = Eigen::Vector3d(v[0], v[1], v[2]);
  viewpoint.orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
  return viewpoint;
}

}  // namespace

std::string_view PcdDataName(PcdData data) {
  switch (data) {
    case PcdData::kAscii:
      return "ascii";
    case PcdData::kBinary:
      return "binary";
    case PcdData::kBinaryCompressed:
      return "binary_compressed";
  }
  return "unknown";
}

absl::StatusOr<PcdHeader> ParsePcdHeader(std::string_view bytes) {
  if (bytes.empty()) {
    return absl::InvalidArgumentError("byte 0: the file is empty; expected a PCD header");
  }
  // The lines are collected first and checked at DATA, so that their order does not matter
  // (PCL writes FIELDS SIZE TYPE COUNT, but nothing in the format depends on it).
  std::optional<Line> version, fields, size, type, count, width, height, viewpoint, points, data;
  const std::array<std::pair<std::string_view, std::optional<Line>*>, 11> keywords = {{
      {"VERSION", &version},
      {"FIELDS", &fields},
      {"COLUMNS", &fields},  // v0.5's name for FIELDS
      {"SIZE", &size},
      {"TYPE", &type},
      {"COUNT", &count},
      {"WIDTH", &width},
      {"HEIGHT", &height},
      {"VIEWPOINT", &viewpoint},
      {"POINTS", &points},
      {"DATA", &data},
  }};
  PcdHeader header;
  LineScanner lines(bytes);
  std::string_view text;
  while (!data && lines.Next(text)) {
    text = StripBlanks(text);
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string_view> words = SplitWords(text, kMaxPcdValuesPerPoint + 2);
    if (words.size() > kMaxPcdValuesPerPoint + 1) {
      return LineError(lines.line_number(), absl::StrCat("more than ", kMaxPcdValuesPerPoint,
                                                         " values on one header line"));
    }
    std::optional<Line>* slot = nullptr;
    for (const auto& [keyword, line] : keywords) {
      if (words[0] == keyword) slot = line;
    }
    if (slot == nullptr) {
      return LineError(lines.line_number(),
                       absl::StrCat("unknown header line ", QuoteForMessage(words[0]),
                                    "; expected ", Absl(kKeywords)));
    }
    if (slot->has_value()) {
      return LineError(lines.line_number(),
                       absl::StrCat("a second ", Absl(words[0]), " line (the first is line ",
                                    (*slot)->number, ")"));
    }
    *slot =
        Line{lines.line_number(), std::vector<std::string_view>(words.begin() + 1, words.end())};
  }
  if (!data) {
    return LineError(lines.line_number() + 1,
                     absl::StrCat("the file ends without a DATA line; expected ", Absl(kKeywords)));
  }
  header.data_offset = lines.offset();
  header.data_line = data->number;

  if (version) {
    double v = 0;
    if (version->values.size() != 1 || !ParseDouble(version->values[0], v) || !(v > 0.49) ||
        !(v < 0.71)) {
      return LineError(version->number, "unsupported VERSION; expected 0.5, 0.6 or 0.7");
    }
  }
  if (!fields || fields->values.empty()) {
    return LineError(fields ? fields->number : data->number,
                     "no FIELDS before DATA; expected the names of the values of a point");
  }
  header.fields_line = fields->number;
  header.fields.resize(fields->values.size());
  for (size_t i = 0; i < header.fields.size(); ++i) {
    header.fields[i].name = std::string(fields->values[i]);
  }
  if (size) PRIMESH_RETURN_IF_ERROR(ParseSizes(*size, *fields, header.fields));
  if (type) PRIMESH_RETURN_IF_ERROR(ParseTypes(*type, *fields, header.fields));
  if (count) PRIMESH_RETURN_IF_ERROR(ParseCounts(*count, *fields, header.fields));
  for (const PcdField& f : header.fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      return LineError(type ? type->number : fields->number,
                       absl::StrCat("field '", f.name, "' has TYPE F and SIZE ", f.size,
                                    "; a floating-point field has SIZE 4 or 8"));
    }
    header.values_per_point += f.count;
    header.point_size += f.bytes();
    if (!f.padding()) header.packed_point_size += f.bytes();
  }
  if (header.values_per_point > kMaxPcdValuesPerPoint) {
    return LineError(count ? count->number : fields->number,
                     absl::StrCat("a point of ", header.values_per_point, " values; at most ",
                                  kMaxPcdValuesPerPoint, " are supported"));
  }

  if (height && !width) return LineError(height->number, "HEIGHT without a WIDTH line");
  if (width) {
    PRIMESH_ASSIGN_OR_RETURN(header.width, ParseCount(*width, "WIDTH"));
  }
  if (height) {
    PRIMESH_ASSIGN_OR_RETURN(header.height, ParseCount(*height, "HEIGHT"));
  }
  const bool width_fits =
      header.height == 0 || header.width <= std::numeric_limits<uint64_t>::max() / header.height;
  if (points) {
    PRIMESH_ASSIGN_OR_RETURN(header.points, ParseCount(*points, "POINTS"));
    if (!width) header.width = header.points;  // v0.5: no WIDTH, an unorganised cloud
  } else if (width && width_fits) {
    header.points = header.width * header.height;
  } else {
    return LineError(data->number, "no POINTS line before DATA; expected the number of points");
  }
  if (!width_fits || header.width * header.height != header.points) {
    return LineError(points ? points->number : data->number,
                     absl::StrCat("POINTS ", header.points, " differs from WIDTH × HEIGHT = ",
                                  header.width, " × ", header.height));
  }
  if (viewpoint) {
    PRIMESH_ASSIGN_OR_RETURN(header.viewpoint, ParseViewpoint(*viewpoint));
  }

  if (data->values.size() != 1) {
    return LineError(data->number, absl::StrCat("DATA takes one value (ascii, binary or "
                                                "binary_compressed); found ",
                                                data->values.size()));
  }
  const std::string_view encoding = data->values[0];
  if (encoding == "ascii") {
    header.data = PcdData::kAscii;
  } else if (encoding == "binary") {
    header.data = PcdData::kBinary;
  } else if (encoding == "binary_compressed") {
    header.data = PcdData::kBinaryCompressed;
  } else {
    return LineError(data->number, absl::StrCat("unknown DATA ", QuoteForMessage(encoding),
                                                "; expected ascii, binary or binary_compressed"));
  }
  return header;
}

}  // namespace primesh::io::internal
