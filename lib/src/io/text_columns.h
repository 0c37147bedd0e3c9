// Internal to io: the names of the columns of an XYZ / PTS / CSV file, from a header line or,
// without one, from the number of columns and the values of the first rows. The rule is the one
// documented with ParseText in primesh/io/read.h; CloudBuilder then maps the names to positions,
// normals, colours and attributes as for every other format.
//
//   std::optional<std::vector<std::string>> names = HeaderColumnNames("X,Y,Z,Intensity");
//   std::vector<std::string> guessed = GuessColumnNames(6, first_rows);  // x y z nx ny nz?
#ifndef PRIMESH_IO_TEXT_COLUMNS_H_
#define PRIMESH_IO_TEXT_COLUMNS_H_

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace primesh::io::internal {

// The separator of the fields of `line` besides white space: ';' when the line has one, else ','.
char DetectDelimiter(std::string_view line);

// The column names of a header line, when it names columns: its fields (without surrounding
// double quotes) include x, y and z, in any case. nullopt for any other line (a title, a date).
std::optional<std::vector<std::string>> HeaderColumnNames(std::string_view line);

// Names for `columns` (at least 3) columns without a header. `sample` holds the first rows, each
// of `columns` values, row after row; it decides between normals, colours and plain attributes.
std::vector<std::string> GuessColumnNames(int columns, std::span<const double> sample);

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_TEXT_COLUMNS_H_
