#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cloud_builder.h"
#include "primesh/core/absl_compat.h"
#include "primesh/core/status_macros.h"
#include "primesh/io/read.h"
#include "text_columns.h"
#include "text_scanning.h"

namespace primesh::io {
namespace {

using internal::FieldScanner;
using internal::LineScanner;

// Enough rows to tell normals from colours, few enough to cost nothing.
constexpr size_t kSampleRows = 1000;

// What a first pass over the start of the file tells.
struct Layout {
  int columns = 0;                 // values per row; 0 when the file has no row
  char delimiter = ',';            // besides white space
  uint64_t header_line = 0;        // the non-comment header line to skip; 0 = none
  std::vector<std::string> names;  // one per column
  uint64_t estimated_rows = 0;     // from the length of the sampled rows
};

// A line holding a single non-negative integer: a PTS point count.
bool IsCountLine(std::string_view line, uint64_t& count) {
  FieldScanner fields(line);
  std::string_view field, more;
  return fields.Next(field) && !fields.Next(more) && internal::ParseUint64(field, count);
}

std::string_view StripCommentMark(std::string_view line) {
  line = internal::StripBlanks(line);
  line.remove_prefix(line.starts_with("//") ? 2 : line.starts_with("#") ? 1 : 0);
  return line;
}

absl::StatusOr<Layout> ScanLayout(std::string_view bytes) {
  Layout layout;
  LineScanner lines(bytes);
  std::string_view line;
  std::string_view header, comment;  // candidates before the first row
  bool any_content = false;          // a row or a header
  bool any_count = false;
  uint64_t first_row_line = 0;
  size_t sampled_bytes = 0;
  std::vector<double> sample;
  while (lines.Next(line)) {
    if (internal::IsBlankOrComment(line)) {
      if (layout.columns == 0 && !internal::StripBlanks(line).empty()) comment = line;
      continue;
    }
    uint64_t count;
    if (IsCountLine(line, count)) {
      any_count = true;
      continue;
    }
    const char delimiter = internal::DetectDelimiter(line);
    FieldScanner fields(line, delimiter);
    std::string_view field;
    double v = 0;
    fields.Next(field);
    if (!any_content && !internal::ParseDouble(field, v)) {
      any_content = true;
      header = line;
      layout.header_line = lines.line_number();
      continue;
    }
    any_content = true;
    if (layout.columns == 0) {
      layout.delimiter = delimiter;
      layout.columns = 1 + fields.CountRest();
      first_row_line = lines.line_number();
      fields = FieldScanner(line, delimiter);
      fields.Next(field);
    }
    // A row the second pass will reject ends the sample.
    const size_t size = sample.size();
    int found = 0;
    bool good = true;
    do {
      good = internal::ParseDouble(field, v);
      sample.push_back(v);
      ++found;
    } while (good && fields.Next(field));
    if (!good || found != layout.columns) {
      sample.resize(size);
      break;
    }
    sampled_bytes += line.size() + 1;
    if (sample.size() == kSampleRows * layout.columns) break;
  }
  if (!any_content && !any_count) {
    return absl::InvalidArgumentError("the file holds no points: only blank lines and comments");
  }

  std::optional<std::vector<std::string>> names;
  if (layout.header_line != 0) {
    names = internal::HeaderColumnNames(header);
    if (names && layout.columns != 0 && static_cast<int>(names->size()) != layout.columns) {
      return absl::DataLossError(absl::StrCat("line ", first_row_line, ": expected ", names->size(),
                                              " numbers (the columns of line ", layout.header_line,
                                              "), found ", layout.columns));
    }
  }
  if (!names && !comment.empty() && layout.columns != 0) {
    names = internal::HeaderColumnNames(StripCommentMark(comment));
    if (names && static_cast<int>(names->size()) != layout.columns) names.reset();
  }
  if (names) {
    layout.names = std::move(*names);
    layout.columns = static_cast<int>(layout.names.size());
  } else if (layout.columns == 0) {
    if (!any_count) {
      return absl::InvalidArgumentError(
          absl::StrCat("the file holds no points: no row of numbers after the header on line ",
                       layout.header_line));
    }
    layout.names = {"x", "y", "z"};  // an empty PTS ("0")
    layout.columns = 3;
  } else if (layout.columns < 3) {
    return absl::InvalidArgumentError(absl::StrCat(
        "line ", first_row_line, ": expected at least 3 numbers (x y z), found ", layout.columns));
  } else {
    layout.names = internal::GuessColumnNames(layout.columns, sample);
  }
  const size_t rows = sample.size() / layout.columns;
  if (rows > 0) layout.estimated_rows = bytes.size() / (sampled_bytes / rows) + 1;
  return layout;
}

absl::Status CountMismatch(uint64_t line, uint64_t declared, uint64_t rows) {
  return absl::DataLossError(
      absl::StrCat("line ", line, ": header says ", declared, " points, body has ", rows));
}

}  // namespace

absl::StatusOr<ReadResult> ParseText(std::string_view bytes, Format format,
                                     const ReadOptions& options) {
  if (format != Format::kXyz && format != Format::kPts && format != Format::kCsv) {
    return absl::InvalidArgumentError(
        absl::StrCat("ParseText reads xyz, pts or csv, not ", Absl(FormatName(format))));
  }
  if (bytes.empty()) return absl::InvalidArgumentError("the file is empty");
  PRIMESH_ASSIGN_OR_RETURN(const Layout layout, ScanLayout(bytes));
  internal::CloudBuilder builder(layout.names, options.max_points);
  PRIMESH_RETURN_IF_ERROR(builder.CheckFields());
  PRIMESH_RETURN_IF_ERROR(builder.Reserve(std::min(layout.estimated_rows, options.max_points)));

  // Each PTS count opens a block of that many rows (scans are concatenated this way).
  std::optional<uint64_t> declared;
  uint64_t declared_total = 0, block_line = 0, block_rows = 0, rows = 0;
  const size_t columns = layout.columns;
  std::vector<double> row(columns);
  LineScanner lines(bytes);
  std::string_view line;
  while (lines.Next(line)) {
    const uint64_t n = lines.line_number();
    if (internal::IsBlankOrComment(line) || n == layout.header_line) continue;
    FieldScanner fields(line, layout.delimiter);
    std::string_view field, first;
    size_t found = 0;
    while (fields.Next(field)) {
      if (found == columns) {
        return absl::DataLossError(absl::StrCat("line ", n, ": expected ", columns,
                                                " numbers, found ",
                                                columns + 1 + fields.CountRest()));
      }
      if (!internal::ParseDouble(field, row[found])) {
        return absl::DataLossError(absl::StrCat("line ", n, ", column ", fields.column(), ": ",
                                                internal::QuoteForMessage(field),
                                                " is not a number"));
      }
      if (found++ == 0) first = field;
    }
    if (found != columns) {
      uint64_t count;
      if (found != 1 || !internal::ParseUint64(first, count)) {
        return absl::DataLossError(
            absl::StrCat("line ", n, ": expected ", columns, " numbers, found ", found));
      }
      if (declared && *declared != block_rows)
        return CountMismatch(block_line, *declared, block_rows);
      declared = count;
      block_line = n;
      block_rows = 0;
      declared_total += count;
      // A count beyond the limit fails before its rows are read; one beyond what the bytes left
      // could hold reserves no more than they could.
      const uint64_t fits = rows + (bytes.size() - lines.offset() + 1) / (2 * columns);
      PRIMESH_RETURN_IF_ERROR(builder.Reserve(
          declared_total > options.max_points ? declared_total : std::min(declared_total, fits)));
      continue;
    }
    ++block_rows;
    ++rows;
    PRIMESH_RETURN_IF_ERROR(builder.Add(row));
  }
  if (declared && *declared != block_rows) return CountMismatch(block_line, *declared, block_rows);
  return std::move(builder).Finish(format, "text");
}

}  // namespace primesh::io
