#include "text_scanning.h"

#include <charconv>
#include <cstring>
#include <limits>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"

namespace primesh::io::internal {

bool LineScanner::Next(std::string_view& line) {
  if (offset_ >= bytes_.size()) return false;
  const char* begin = bytes_.data() + offset_;
  const size_t left = bytes_.size() - offset_;
  const void* newline = std::memchr(begin, '\n', left);
  size_t length = newline != nullptr ? static_cast<const char*>(newline) - begin : left;
  offset_ += newline != nullptr ? length + 1 : length;
  if (length > 0 && begin[length - 1] == '\r') --length;
  line = std::string_view(begin, length);
  ++next_line_;
  return true;
}

bool FieldScanner::Next(std::string_view& field) {
  while (pos_ < line_.size() && IsBlank(line_[pos_])) ++pos_;
  if (pos_ >= line_.size()) return false;
  ++column_;
  if (delimiter_ != '\0' && line_[pos_] == delimiter_) {
    // The previous field's delimiter was consumed with it, so this one closes an empty field.
    ++pos_;
    field = std::string_view();
    return true;
  }
  const size_t begin = pos_;
  // Without a delimiter a NUL byte is an ordinary character: ending fields there would return
  // empty fields forever.
  while (pos_ < line_.size() && !IsBlank(line_[pos_]) &&
         (delimiter_ == '\0' || line_[pos_] != delimiter_)) {
    ++pos_;
  }
  field = line_.substr(begin, pos_ - begin);
  while (pos_ < line_.size() && IsBlank(line_[pos_])) ++pos_;
  if (delimiter_ != '\0' && pos_ < line_.size() && line_[pos_] == delimiter_) ++pos_;
  return true;
}

int FieldScanner::CountRest() {
  int n = 0;
  std::string_view field;
  while (Next(field)) ++n;
  return n;
}

std::string_view StripBlanks(std::string_view s) {
  size_t begin = 0, end = s.size();
  while (begin < end && IsBlank(s[begin])) ++begin;
  while (end > begin && IsBlank(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

bool IsBlankOrComment(std::string_view s) {
  s = StripBlanks(s);
  return s.empty() || s[0] == '#' || (s.size() >= 2 && s[0] == '/' && s[1] == '/');
}

bool ParseDouble(std::string_view s, double& out) {
  const char* begin = s.data();
  const char* const end = begin + s.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && *begin == '-') return false;  // "+-1"
  }
  const auto [stop, error] = std::from_chars(begin, end, out);
  if (stop != end || begin == end) return false;
  if (error == std::errc::result_out_of_range) {
    // from_chars reports both overflow and underflow this way and leaves `out` untouched; an
    // exponent with a minus sign is the only way to underflow.
    const bool negative = *begin == '-';
    const std::string_view digits(begin, end - begin);
    const size_t e = digits.find_first_of("eE");
    const bool underflow =
        e != std::string_view::npos && e + 1 < digits.size() && digits[e + 1] == '-';
    const double magnitude = underflow ? 0.0 : std::numeric_limits<double>::infinity();
    out = negative ? -magnitude : magnitude;
    return true;
  }
  return error == std::errc();
}

bool ParseUint64(std::string_view s, uint64_t& out) {
  const char* const end = s.data() + s.size();
  const auto [stop, error] = std::from_chars(s.data(), end, out);
  return error == std::errc() && stop == end && !s.empty();
}

std::string QuoteForMessage(std::string_view s) {
  constexpr size_t kMax = 40;
  if (s.size() <= kMax) return absl::StrCat("'", absl::CHexEscape(Absl(s)), "'");
  return absl::StrCat("'", absl::CHexEscape(Absl(s.substr(0, kMax))), "…'");
}

}  // namespace primesh::io::internal
