#include "ply_header.h"

#include <algorithm>
#include <array>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "text_scanning.h"

namespace primesh::io::internal {
namespace {

absl::Status HeaderError(uint64_t line, std::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("line ", line, ": ", Absl(what)));
}

// The white-space separated words of a header line; more than kMaxWords is reported as
// kMaxWords + 1, which no keyword accepts.
struct Words {
  static constexpr int kMaxWords = 6;
  std::array<std::string_view, kMaxWords> word;
  int count = 0;
};

Words SplitWords(std::string_view line) {
  Words w;
  FieldScanner fields(line);
  std::string_view field;
  while (fields.Next(field)) {
    if (w.count == Words::kMaxWords) {
      ++w.count;
      break;
    }
    w.word[w.count++] = field;
  }
  return w;
}

absl::StatusOr<PlyType> ParseType(std::string_view name, uint64_t line) {
  std::optional<PlyType> type = ParsePlyType(name);
  if (!type) {
    return HeaderError(line, absl::StrCat("expected a property type (", Absl(kPlyTypeNames),
                                          "), found ", QuoteForMessage(name)));
  }
  return *type;
}

absl::Status ParseFormat(const Words& w, uint64_t line, PlyHeader& header) {
  if (w.count != 3) {
    return HeaderError(line, "expected 'format <encoding> <version>', e.g. 'format ascii 1.0'");
  }
  const std::string_view encoding = w.word[1];
  if (encoding == "ascii") {
    header.encoding = PlyEncoding::kAscii;
  } else if (encoding == "binary_little_endian") {
    header.encoding = PlyEncoding::kBinaryLittleEndian;
  } else if (encoding == "binary_big_endian") {
    header.encoding = PlyEncoding::kBinaryBigEndian;
  } else {
    return HeaderError(line,
                       absl::StrCat("expected the encoding 'ascii', 'binary_little_endian' or "
                                    "'binary_big_endian', found ",
                                    QuoteForMessage(encoding)));
  }
  header.encoding_name = std::string(encoding);
  return absl::OkStatus();
}

absl::Status ParseElement(const Words& w, uint64_t line, PlyHeader& header) {
  if (w.count != 3) return HeaderError(line, "expected 'element <name> <count>'");
  PlyElement element;
  element.name = std::string(w.word[1]);
  element.line = line;
  if (!ParseUint64(w.word[2], element.count)) {
    return HeaderError(line, absl::StrCat("expected a non-negative element count, found ",
                                          QuoteForMessage(w.word[2])));
  }
  header.elements.push_back(std::move(element));
  return absl::OkStatus();
}

absl::Status ParseProperty(const Words& w, uint64_t line, PlyHeader& header) {
  if (header.elements.empty()) {
    return HeaderError(line, "expected an 'element' line before the first 'property'");
  }
  PlyProperty property;
  if (w.count >= 2 && w.word[1] == "list") {
    if (w.count != 5) {
      return HeaderError(line, "expected 'property list <count type> <item type> <name>'");
    }
    PRIMESH_ASSIGN_OR_RETURN(const PlyType count_type, ParseType(w.word[2], line));
    if (!IsPlyInteger(count_type)) {
      return HeaderError(line, absl::StrCat("expected an integer type for the list count, found ",
                                            QuoteForMessage(w.word[2])));
    }
    property.list_count = count_type;
    PRIMESH_ASSIGN_OR_RETURN(property.type, ParseType(w.word[3], line));
    property.name = std::string(w.word[4]);
  } else {
    if (w.count != 3) return HeaderError(line, "expected 'property <type> <name>'");
    PRIMESH_ASSIGN_OR_RETURN(property.type, ParseType(w.word[1], line));
    property.name = std::string(w.word[2]);
  }
  header.elements.back().properties.push_back(std::move(property));
  return absl::OkStatus();
}

}  // namespace

bool PlyElement::has_lists() const {
  return std::any_of(properties.begin(), properties.end(),
                     [](const PlyProperty& p) { return p.is_list(); });
}

size_t PlyElement::min_row_size() const {
  size_t size = 0;
  for (const PlyProperty& p : properties) size += PlyTypeSize(p.is_list() ? *p.list_count : p.type);
  return size;
}

absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes) {
  LineScanner lines(bytes);
  std::string_view line;
  if (!lines.Next(line)) return HeaderError(1, "expected the PLY magic 'ply'; the file is empty");
  if (StripBlanks(line) != "ply") {
    return HeaderError(1,
                       absl::StrCat("expected the PLY magic 'ply', found ", QuoteForMessage(line)));
  }
  PlyHeader header;
  bool has_format = false;
  while (lines.Next(line)) {
    const uint64_t n = lines.line_number();
    const Words w = SplitWords(line);
    if (w.count == 0) continue;
    const std::string_view keyword = w.word[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (has_format) return HeaderError(n, "expected one 'format' line, found a second");
      PRIMESH_RETURN_IF_ERROR(ParseFormat(w, n, header));
      has_format = true;
    } else if (keyword == "element") {
      PRIMESH_RETURN_IF_ERROR(ParseElement(w, n, header));
    } else if (keyword == "property") {
      PRIMESH_RETURN_IF_ERROR(ParseProperty(w, n, header));
    } else if (keyword == "end_header") {
      if (!has_format) return HeaderError(n, "expected a 'format' line before 'end_header'");
      header.body_offset = lines.offset();
      header.body_line = n + 1;
      return header;
    } else {
      return HeaderError(n, absl::StrCat("expected 'format', 'element', 'property', 'comment', "
                                         "'obj_info' or 'end_header', found ",
                                         QuoteForMessage(keyword)));
    }
  }
  return HeaderError(lines.line_number() + 1, "expected 'end_header'; the file ends in the header");
}

}  // namespace primesh::io::internal
