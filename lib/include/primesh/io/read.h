// Reading point clouds: PLY (ascii, binary little/big endian), XYZ / PTS / CSV text, PCD (ascii,
// binary, binary_compressed) and LAS 1.2–1.4. The format is told by the file's magic bytes, then
// by its extension. Points with a non-finite coordinate are dropped and counted.
//
//   PRIMESH_ASSIGN_OR_RETURN(io::ReadResult scan, io::ReadPointCloud("room.pcd"));
//   std::cout << scan.cloud.size() << " points, " << scan.dropped << " dropped\n";
//
// Every failure is an absl::Status that names the file, the line or byte offset of the fault and
// what was expected there: kNotFound / kPermissionDenied when the file cannot be opened,
// kInvalidArgument for an unknown format or a bad header, kDataLoss for a truncated or corrupt
// body, kUnimplemented for LAZ, kResourceExhausted beyond ReadOptions::max_points.
#ifndef PRIMESH_IO_READ_H_
#define PRIMESH_IO_READ_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"

namespace primesh::io {

enum class Format { kPly, kXyz, kPts, kCsv, kPcd, kLas, kLaz };

// "ply", "xyz", "pts", "csv", "pcd", "las", "laz".
std::string_view FormatName(Format format);

struct ReadOptions {
  // More valid points than this gives kResourceExhausted (before the body is read where the
  // header tells the count). Protects a service from a file that would not fit in memory.
  uint64_t max_points = 500'000'000;
  // The format to assume; unset = told from the magic bytes, then from the extension.
  std::optional<Format> format;
};

struct ReadResult {
  cloud::PointCloud cloud;
  Format format = Format::kPly;
  // How the body is stored: PLY "ascii" / "binary_little_endian" / "binary_big_endian"; PCD
  // "ascii" / "binary" / "binary_compressed"; text "text"; LAS "las1.<minor>/format<N>".
  std::string encoding;
  // Points dropped for a non-finite coordinate (NaN rows of organised PCD clouds among them).
  uint64_t dropped = 0;
  // The per-point fields as the file names them, in file order ("x", "y", "z", "rgb", …).
  std::vector<std::string> attributes;
};

// The whole file at `path` as bytes (a token, a certificate); errors are prefixed with the path.
absl::StatusOr<std::string> ReadFile(const std::string& path);

// Reads the file at `path`. Errors are prefixed with the path.
absl::StatusOr<ReadResult> ReadPointCloud(const std::string& path, const ReadOptions& options = {});

// Parses a file's bytes; `name` is its path or name, used for the extension and in messages.
absl::StatusOr<ReadResult> ParsePointCloud(std::string_view bytes, std::string_view name,
                                           const ReadOptions& options = {});

// The format of `bytes`, from the magic bytes ("ply\n", "# .PCD"/"VERSION", "LASF") and then the
// extension of `name` (.ply .xyz .txt .pts .csv .pcd .las .laz); kInvalidArgument if neither tells.
absl::StatusOr<Format> DetectFormat(std::string_view bytes, std::string_view name);

// The parsers behind ParsePointCloud, one per format family. Messages carry the position of the
// fault but not the file name.

// PLY, ascii or binary of either byte order: the scalar properties of the `vertex` element, in
// any order and of any type, become fields (x y z, normals, colours, the rest attributes by
// name); list properties and every other element are skipped, but must be complete. Header
// faults are kInvalidArgument "line <n>: expected …", an empty input among them. A body that ends
// early is kDataLoss "byte <offset>: the body ends after <k> of <n> vertices" (binary) or
// "line <n>: …" (ascii), as is an ascii row of the wrong length or with a non-number. A vertex
// count beyond max_points fails before the body is read, and one beyond what the bytes could
// hold allocates nothing. Bytes after the last element are ignored. An ascii float property is
// rounded to float, as a binary file would hold it. encoding = the format line's.
absl::StatusOr<ReadResult> ParsePly(std::string_view bytes, const ReadOptions& options);

// XYZ, PTS or CSV text (`format` = kXyz, kPts or kCsv, recorded in the result; encoding "text"):
// one point per line, fields separated by white space and commas, or by white space and
// semicolons when the first row has a semicolon (decimal commas are not supported). Blank lines
// and lines starting with '#' or '//' are skipped. Numbers are C-locale decimals; nan and inf are
// accepted, and the points they make non-finite are dropped and counted.
//
// Columns. The first line that is not a comment or a count is a header when its first field is
// not a number; when its fields include x, y and z (any case, optionally in double quotes) they
// name the columns, and the rows must have as many numbers; other headers are skipped. The last
// comment before the first row names the columns the same way when it fits the rows
// (CloudCompare writes "//X,Y,Z,R,G,B"). Otherwise the count of numbers in the first row decides,
// judged on the first 1000 rows:
//   3  x y z
//   4  x y z intensity
//   6  x y z nx ny nz   when columns 4–6 are unit vectors (or zero) in every row,
//      x y z red green blue   when they are integers in [0, 255],
//      else x y z column4 column5 column6
//   7  x y z intensity red green blue   (PTS) when columns 5–7 are integers in [0, 255],
//      else x y z intensity column5 column6 column7
//   9  x y z red green blue nx ny nz   when 4–6 are colours and 7–9 unit vectors,
//      x y z nx ny nz red green blue   when the other way round, else x y z column4 … column9
//   5, 8, 10 or more: x y z column4 … columnN.   Fewer than 3: kInvalidArgument.
//
// PTS counts. A line holding a single integer (any of the three formats; PTS files start with
// one) declares how many rows follow until the next such line or the end; a block of another
// length is kDataLoss "line <n>: header says N points, body has M" (rows dropped as non-finite
// count as rows). A count beyond max_points fails before its rows are read.
//
// Errors: an empty file, or one without a single row or header, is kInvalidArgument (as an
// empty PLY is); a row of the wrong length is kDataLoss "line 17: expected 6 numbers, found 4"
// and a field that is not a number kDataLoss "line 17, column 3: 'abc' is not a number". A file
// with a header naming x, y and z, or a count of 0, and no row is an empty cloud.
absl::StatusOr<ReadResult> ParseText(std::string_view bytes, Format format,
                                     const ReadOptions& options);

// PCD v0.5–0.7 (encoding = the DATA line's: ascii, binary or binary_compressed, the last LZF
// compressed and stored field by field). TYPE F/I/U of SIZE 1/2/4/8; a COUNT > 1 field gives
// attributes <name>_0, <name>_1, …; "_" fields are padding and skipped; rgb/rgba (4 bytes, packed
// 0x00RRGGBB / 0xAARRGGBB) become colours. `attributes` lists the file's fields (a COUNT > 1 field
// once, padding left out). NaN points of organised clouds are dropped and counted; VIEWPOINT sets
// cloud.viewpoint. Header faults are kInvalidArgument "line <n>: …"; a short or corrupt body
// kDataLoss "byte <offset>: …" (binary) or "line <n>: …" (ascii). POINTS beyond max_points, or
// beyond what the bytes could hold, fails before anything is allocated.
absl::StatusOr<ReadResult> ParsePcd(std::string_view bytes, const ReadOptions& options);

// LAS 1.2–1.4, point formats 0–10 (encoding "las1.<minor>/format<N>"): x y z = the stored
// integers · scale + offset, rounded to float (about 0.5 m at 4·10⁶: georeferenced coordinates
// lose precision); attributes intensity, return_number, number_of_returns, classification,
// scan_angle (degrees), user_data, point_source_id, and gps_time and nir where the format has
// them; RGB becomes colours, shifted from 16 to 8 bits when any value exceeds 255. Extra bytes
// and VLRs are skipped. Header faults are kInvalidArgument "byte <offset>: …"; LAZ-compressed
// points kUnimplemented; a file that ends inside the header or the points kDataLoss.
absl::StatusOr<ReadResult> ParseLas(std::string_view bytes, const ReadOptions& options);

}  // namespace primesh::io

#endif  // PRIMESH_IO_READ_H_
