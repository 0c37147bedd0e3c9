// Internal to io: the line, field and number scanning every text format shares (XYZ / PTS / CSV
// rows, the PLY header and ascii body; usable for the PCD header and ascii body too). Numbers go
// through std::from_chars: locale-independent, exact, and many times faster than strtod or
// streams.
//
//   LineScanner lines(bytes);
//   std::string_view line;
//   while (lines.Next(line)) {
//     FieldScanner fields(line, ',');
//     std::string_view field;
//     while (fields.Next(field)) {
//       double v;
//       if (!ParseDouble(field, v)) return Error(lines.line_number(), fields.column(), field);
//     }
//   }
#ifndef PRIMESH_IO_TEXT_SCANNING_H_
#define PRIMESH_IO_TEXT_SCANNING_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace primesh::io::internal {

// Splits bytes into lines at '\n', dropping one '\r' before it (CRLF files). A last line without
// a terminator is still a line; an empty input has no lines.
class LineScanner {
 public:
  // Starts at `offset`; the line there is number `first_line` (1-based).
  explicit LineScanner(std::string_view bytes, size_t offset = 0, uint64_t first_line = 1)
      : bytes_(bytes),
        offset_(offset < bytes.size() ? offset : bytes.size()),
        next_line_(first_line) {}

  // The next line without its terminator; false at the end of the bytes.
  bool Next(std::string_view& line);

  // The number of the line Next returned last (first_line − 1 before the first call).
  uint64_t line_number() const { return next_line_ - 1; }
  // Where the next line begins: the byte after the terminator of the line returned last.
  size_t offset() const { return offset_; }
  bool done() const { return offset_ >= bytes_.size(); }

 private:
  std::string_view bytes_;
  size_t offset_;
  uint64_t next_line_;
};

// Splits one line into fields. Runs of spaces and tabs separate fields; so does a `delimiter`
// (unless it is '\0') with optional white space around it, and two delimiters in a row enclose
// an empty field ("1, 2,3" → "1" "2" "3"; "1,,3" → "1" "" "3"). A delimiter that ends the line
// opens no field ("1,2," → "1" "2").
class FieldScanner {
 public:
  explicit FieldScanner(std::string_view line, char delimiter = '\0')
      : line_(line), delimiter_(delimiter) {}

  // The next field; false when the line has no more.
  bool Next(std::string_view& field);
  // The 1-based position in the line of the field Next returned last.
  int column() const { return column_; }
  // Consumes the remaining fields and returns how many there were.
  int CountRest();

 private:
  std::string_view line_;
  char delimiter_;
  size_t pos_ = 0;
  int column_ = 0;
};

inline bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string_view StripBlanks(std::string_view s);

// True when `s` is blank or a comment: its first non-blank characters are `#` or `//`.
bool IsBlankOrComment(std::string_view s);

// Parses the whole of `s` as a decimal floating-point number: an optional sign ('+' included,
// which printf writes and from_chars alone rejects), "nan", "inf" and "infinity" in any case.
// Magnitudes beyond double become ±infinity, those below it ±0. False if any character is left.
bool ParseDouble(std::string_view s, double& out);

// Parses the whole of `s` as a non-negative decimal integer that fits in uint64_t.
bool ParseUint64(std::string_view s, uint64_t& out);

// `s` quoted and C-escaped for an error message, cut to a few dozen characters so that a line of
// binary junk does not flood a log: 'abc', '\x01\x02…'.
std::string QuoteForMessage(std::string_view s);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_TEXT_SCANNING_H_
