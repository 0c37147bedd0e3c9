#include "text_columns.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "text_scanning.h"

namespace primesh::io::internal {
namespace {

// Exported normals are unit vectors printed to a few decimals (0.577 0.577 0.577 has norm
// 0.9994); a zero vector stands for a point without a normal in some exporters.
bool LooksLikeNormals(int columns, std::span<const double> sample, int first) {
  bool any_unit = false;
  for (size_t row = 0; row + columns <= sample.size(); row += columns) {
    const double a = sample[row + first], b = sample[row + first + 1], c = sample[row + first + 2];
    if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) continue;
    const double norm2 = a * a + b * b + c * c;
    if (norm2 == 0) continue;
    if (std::abs(std::sqrt(norm2) - 1.0) > 0.01) return false;
    any_unit = true;
  }
  return any_unit;
}

// Colours are 8-bit integers; fractions in [0, 1] are kept as attributes rather than rounded to
// 0 or 1.
bool LooksLikeColors(int columns, std::span<const double> sample, int first) {
  bool any = false;
  for (size_t row = 0; row + columns <= sample.size(); row += columns) {
    for (int k = first; k < first + 3; ++k) {
      const double v = sample[row + k];
      if (!std::isfinite(v)) continue;
      if (v < 0 || v > 255 || v != std::floor(v)) return false;
      any = true;
    }
  }
  return any;
}

}  // namespace

char DetectDelimiter(std::string_view line) {
  return line.find(';') != std::string_view::npos ? ';' : ',';
}

std::optional<std::vector<std::string>> HeaderColumnNames(std::string_view line) {
  FieldScanner fields(line, DetectDelimiter(line));
  std::vector<std::string> names;
  bool axis[3] = {false, false, false};
  std::string_view field;
  while (fields.Next(field)) {
    if (field.size() >= 2 && field.front() == '"' && field.back() == '"') {
      field = field.substr(1, field.size() - 2);
    }
    if (field.empty()) return std::nullopt;
    std::string name(field);
    const std::string lower = absl::AsciiStrToLower(name);
    for (int a = 0; a < 3; ++a) axis[a] = axis[a] || lower == std::string(1, "xyz"[a]);
    names.push_back(std::move(name));
  }
  if (!axis[0] || !axis[1] || !axis[2]) return std::nullopt;
  return names;
}

std::vector<std::string> GuessColumnNames(int columns, std::span<const double> sample) {
  static const std::vector<std::string> kNormals = {"nx", "ny", "nz"};
  static const std::vector<std::string> kColors = {"red", "green", "blue"};
  std::vector<std::string> names = {"x", "y", "z"};
  auto append = [&](const std::vector<std::string>& more) {
    names.insert(names.end(), more.begin(), more.end());
  };
  if (columns == 4 || columns == 7) {
    names.push_back("intensity");
    if (columns == 7 && LooksLikeColors(columns, sample, 4)) append(kColors);
  } else if (columns == 6 && LooksLikeNormals(columns, sample, 3)) {
    append(kNormals);
  } else if (columns == 6 && LooksLikeColors(columns, sample, 3)) {
    append(kColors);
  } else if (columns == 9 && LooksLikeColors(columns, sample, 3) &&
             LooksLikeNormals(columns, sample, 6)) {
    append(kColors);
    append(kNormals);
  } else if (columns == 9 && LooksLikeNormals(columns, sample, 3) &&
             LooksLikeColors(columns, sample, 6)) {
    append(kNormals);
    append(kColors);
  }
  // The columns no rule names keep their 1-based position, as error messages count them.
  for (int c = static_cast<int>(names.size()); c < columns; ++c) {
    names.push_back(absl::StrCat("column", c + 1));
  }
  return names;
}

}  // namespace primesh::io::internal
