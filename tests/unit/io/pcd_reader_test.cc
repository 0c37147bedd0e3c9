// ParsePcd against PCD files written here in each encoding, then against broken ones.
#include <lzf.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/core/absl_compat.h"
#include "primesh/io/read.h"

namespace primesh::io {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// A test-local PCD writer: the header as PCL writes it and the three body encodings.

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
};

struct PcdFile {
  std::vector<Field> fields;
  // One value per element of every field, padding included. A packed colour field (rgb, rgba)
  // takes its 0xAARRGGBB bits as an integer.
  std::vector<std::vector<double>> rows;
  uint64_t width = 0;  // 0: rows.size()
  uint64_t height = 1;
  std::optional<std::string> viewpoint = "0 0 0 1 0 0 0";
  std::string version = "0.7";
  bool count_line = true;
  // binary_compressed: keep the padding fields' bytes in the field-major body (PCL drops them).
  bool compress_padding = false;
};

bool IsPacked(const Field& f) { return (f.name == "rgb" || f.name == "rgba") && f.size == 4; }

std::string Header(const PcdFile& file, std::string_view data) {
  std::vector<std::string> names, sizes, types, counts;
  for (const Field& f : file.fields) {
    names.push_back(f.name);
    sizes.push_back(absl::StrCat(f.size));
    types.push_back(std::string(1, f.type));
    counts.push_back(absl::StrCat(f.count));
  }
  const uint64_t width = file.width != 0 ? file.width : file.rows.size();
  std::string h =
      absl::StrCat("# .PCD v", file.version, " - Point Cloud Data file format\n", "VERSION ",
                   file.version, "\nFIELDS ", absl::StrJoin(names, " "), "\nSIZE ",
                   absl::StrJoin(sizes, " "), "\nTYPE ", absl::StrJoin(types, " "), "\n");
  if (file.count_line) absl::StrAppend(&h, "COUNT ", absl::StrJoin(counts, " "), "\n");
  absl::StrAppend(&h, "WIDTH ", width, "\nHEIGHT ", file.height, "\n");
  if (file.viewpoint) absl::StrAppend(&h, "VIEWPOINT ", *file.viewpoint, "\n");
  absl::StrAppend(&h, "POINTS ", width * file.height, "\nDATA ", Absl(data), "\n");
  return h;
}

template <typename T>
void Append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

void AppendValue(std::string& out, const Field& f, double v) {
  if (IsPacked(f)) {
    const uint32_t bits = static_cast<uint32_t>(v);
    if (f.type == 'F') {
      Append(out, std::bit_cast<float>(bits));
    } else {
      Append(out, bits);
    }
    return;
  }
  switch (f.type) {
    case 'F':
      if (f.size == 4) Append(out, static_cast<float>(v));
      if (f.size == 8) Append(out, v);
      return;
    case 'I':
      if (f.size == 1) Append(out, static_cast<int8_t>(v));
      if (f.size == 2) Append(out, static_cast<int16_t>(v));
      if (f.size == 4) Append(out, static_cast<int32_t>(v));
      if (f.size == 8) Append(out, static_cast<int64_t>(v));
      return;
    default:
      if (f.size == 1) Append(out, static_cast<uint8_t>(v));
      if (f.size == 2) Append(out, static_cast<uint16_t>(v));
      if (f.size == 4) Append(out, static_cast<uint32_t>(v));
      if (f.size == 8) Append(out, static_cast<uint64_t>(v));
      return;
  }
}

std::string AsciiValue(const Field& f, double v) {
  char text[64];
  if (IsPacked(f) && f.type == 'F') {
    std::snprintf(text, sizeof(text), "%.9g", std::bit_cast<float>(static_cast<uint32_t>(v)));
  } else if (f.type == 'F') {
    std::snprintf(text, sizeof(text), f.size == 4 ? "%.9g" : "%.17g", v);
  } else if (f.type == 'I') {
    std::snprintf(text, sizeof(text), "%lld", static_cast<long long>(v));
  } else {
    std::snprintf(text, sizeof(text), "%llu", static_cast<unsigned long long>(v));
  }
  return text;
}

std::string WriteAscii(const PcdFile& file) {
  std::string out = Header(file, "ascii");
  for (const std::vector<double>& row : file.rows) {
    std::vector<std::string> words;
    size_t k = 0;
    for (const Field& f : file.fields) {
      for (int e = 0; e < f.count; ++e) words.push_back(AsciiValue(f, row[k++]));
    }
    absl::StrAppend(&out, absl::StrJoin(words, " "), "\n");
  }
  return out;
}

std::string WriteBinary(const PcdFile& file) {
  std::string out = Header(file, "binary");
  for (const std::vector<double>& row : file.rows) {
    size_t k = 0;
    for (const Field& f : file.fields) {
      for (int e = 0; e < f.count; ++e) AppendValue(out, f, row[k++]);
    }
  }
  return out;
}

// The uncompressed body of binary_compressed: field by field, all points' values of one field
// before the next.
std::string FieldMajorBody(const PcdFile& file) {
  std::string body;
  size_t first = 0;  // the row index of the field's first element
  for (const Field& f : file.fields) {
    if (f.name != "_" || file.compress_padding) {
      for (const std::vector<double>& row : file.rows) {
        for (int e = 0; e < f.count; ++e) AppendValue(body, f, row[first + e]);
      }
    }
    first += f.count;
  }
  return body;
}

std::string Compress(std::string_view body) {
  std::string out;
  Append(out, uint32_t{0});
  Append(out, static_cast<uint32_t>(body.size()));
  if (body.empty()) return out;
  std::string stream(body.size() + body.size() / 16 + 64, '\0');
  const unsigned int n = lzf_compress(body.data(), body.size(), stream.data(), stream.size());
  EXPECT_GT(n, 0u);
  const uint32_t size = n;
  std::memcpy(out.data(), &size, 4);
  out.append(stream.data(), n);
  return out;
}

std::string WriteCompressed(const PcdFile& file) {
  return Header(file, "binary_compressed") + Compress(FieldMajorBody(file));
}

std::string Write(const PcdFile& file, std::string_view encoding) {
  if (encoding == "ascii") return WriteAscii(file);
  if (encoding == "binary") return WriteBinary(file);
  return WriteCompressed(file);
}

PcdFile Xyz(std::vector<std::vector<double>> rows) {
  PcdFile file;
  file.fields = {{"x"}, {"y"}, {"z"}};
  file.rows = std::move(rows);
  return file;
}

ReadOptions Limit(uint64_t max_points) {
  ReadOptions options;
  options.max_points = max_points;
  return options;
}

ReadOptions PcdFormat() {
  ReadOptions options;
  options.format = Format::kPcd;
  return options;
}

absl::StatusCode Code(std::string_view bytes, const ReadOptions& options = {}) {
  return ParsePcd(bytes, options).status().code();
}

std::vector<double> Values(const ReadResult& r, std::string_view name) {
  const cloud::ScalarAttribute* a = r.cloud.FindAttribute(name);
  return a != nullptr ? a->values : std::vector<double>{};
}

// ---------------------------------------------------------------------------------------------
// Round trips, in every encoding.

class PcdEncodingTest : public ::testing::TestWithParam<std::string> {};

INSTANTIATE_TEST_SUITE_P(Encodings, PcdEncodingTest,
                         ::testing::Values("ascii", "binary", "binary_compressed"),
                         [](const auto& info) { return info.param; });

TEST_P(PcdEncodingTest, EveryTypeAndSizeRoundTripsExactly) {
  PcdFile file;
  file.fields = {{"x", 4, 'F'},   {"y", 4, 'F'},   {"z", 8, 'F'},   {"i8", 1, 'I'},
                 {"u8", 1, 'U'},  {"i16", 2, 'I'}, {"u16", 2, 'U'}, {"i32", 4, 'I'},
                 {"u32", 4, 'U'}, {"i64", 8, 'I'}, {"u64", 8, 'U'}, {"f64", 8, 'F'},
                 {"f32", 4, 'F'}};
  const double f = static_cast<float>(0.1);  // exactly representable as a float
  file.rows = {
      {f, -2.5, 1e-3, -128, 255, -32768, 65535, -2147483648.0, 4294967295.0, -9007199254740992.0,
       9007199254740992.0, 0.1, static_cast<float>(3.4e38)},
      {-1e6, 1e-30, -123456.789012345, 127, 0, 32767, 0, 2147483647, 0, 9007199254740991.0, 0,
       -1e300, static_cast<float>(-1.17549435e-38)},
      {0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, 5e-324, 0},
  };
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kPcd);
  EXPECT_EQ(r->encoding, GetParam());
  EXPECT_EQ(r->dropped, 0u);
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "i8", "u8", "i16", "u16", "i32", "u32",
                                         "i64", "u64", "f64", "f32"));
  ASSERT_EQ(r->cloud.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r->cloud.positions[i].x(), static_cast<float>(file.rows[i][0])) << i;
    EXPECT_EQ(r->cloud.positions[i].y(), static_cast<float>(file.rows[i][1])) << i;
    EXPECT_EQ(r->cloud.positions[i].z(), static_cast<float>(file.rows[i][2])) << i;
  }
  const char* names[] = {"i8", "u8", "i16", "u16", "i32", "u32", "i64", "u64", "f64", "f32"};
  for (size_t a = 0; a < std::size(names); ++a) {
    const std::vector<double> values = Values(*r, names[a]);
    ASSERT_EQ(values.size(), 3u) << names[a];
    for (size_t i = 0; i < 3; ++i) EXPECT_EQ(values[i], file.rows[i][3 + a]) << names[a] << i;
  }
  EXPECT_FALSE(r->cloud.has_colors());
  EXPECT_FALSE(r->cloud.has_normals());
  EXPECT_TRUE(r->cloud.Validate().ok());
}

TEST_P(PcdEncodingTest, PackedFloatRgbDecodesToColours) {
  PcdFile file = Xyz({{0, 0, 0, 0x00ff8001}, {1, 2, 3, 0x000a0b0c}, {4, 5, 6, 0x007f0000}});
  file.fields.push_back({"rgb", 4, 'F'});
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "rgb"));
  EXPECT_THAT(r->cloud.attributes, IsEmpty());
  using Rgb = std::array<uint8_t, 3>;
  EXPECT_THAT(r->cloud.colors,
              ElementsAre(Rgb{0xff, 0x80, 0x01}, Rgb{0x0a, 0x0b, 0x0c}, Rgb{0x7f, 0x00, 0x00}));
}

TEST_P(PcdEncodingTest, PackedUintRgbaDecodesToColoursIgnoringAlpha) {
  PcdFile file = Xyz({{0, 0, 0, 0xff102030u}, {1, 1, 1, 0x00fffefdu}});
  file.fields.push_back({"rgba", 4, 'U'});
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "rgba"));
  using Rgb = std::array<uint8_t, 3>;
  EXPECT_THAT(r->cloud.colors, ElementsAre(Rgb{0x10, 0x20, 0x30}, Rgb{0xff, 0xfe, 0xfd}));
}

TEST_P(PcdEncodingTest, NormalsAndScalarsMapLikeEveryFormat) {
  PcdFile file = Xyz({{0, 0, 0, 0, 0, 2, 0.5}, {1, 0, 0, 3, 0, 0, 0.25}});
  file.fields.insert(file.fields.end(), {{"normal_x"}, {"normal_y"}, {"normal_z"}, {"curvature"}});
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->cloud.has_normals());
  EXPECT_EQ(r->cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(r->cloud.normals[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_THAT(Values(*r, "curvature"), ElementsAre(0.5, 0.25));
}

TEST_P(PcdEncodingTest, CountAboveOneNamesTheElements) {
  PcdFile file = Xyz({{0, 0, 0, 1, 2, 3, 7}, {1, 1, 1, 4, 5, 6, 8}});
  file.fields.push_back({"hist", 4, 'F', 3});
  file.fields.push_back({"label", 4, 'U'});
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "hist", "label"));
  EXPECT_THAT(Values(*r, "hist_0"), ElementsAre(1, 4));
  EXPECT_THAT(Values(*r, "hist_1"), ElementsAre(2, 5));
  EXPECT_THAT(Values(*r, "hist_2"), ElementsAre(3, 6));
  EXPECT_THAT(Values(*r, "label"), ElementsAre(7, 8));
}

TEST_P(PcdEncodingTest, PaddingFieldsAreSkipped) {
  PcdFile file = Xyz({{1, 2, 3, 9, 9, 9, 9, 0.5}, {4, 5, 6, 9, 9, 9, 9, 0.75}});
  file.fields.insert(file.fields.begin() + 3, {"_", 1, 'U', 4});
  file.fields.push_back({"intensity"});
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "intensity"));
  ASSERT_EQ(r->cloud.attributes.size(), 1u);
  EXPECT_THAT(Values(*r, "intensity"), ElementsAre(0.5, 0.75));
  EXPECT_EQ(r->cloud.positions[1], Eigen::Vector3f(4, 5, 6));
}

TEST_P(PcdEncodingTest, OrganisedCloudDropsAndCountsNanPoints) {
  PcdFile file =
      Xyz({{0, 0, 0}, {kNan, kNan, kNan}, {1, 0, 0}, {0, 1, 0}, {1, 1, kNan}, {2, 2, 2}});
  file.width = 3;
  file.height = 2;
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.size(), 4u);
  EXPECT_EQ(r->dropped, 2u);
  EXPECT_EQ(r->cloud.positions[3], Eigen::Vector3f(2, 2, 2));
}

TEST_P(PcdEncodingTest, ViewpointIsKept) {
  PcdFile file = Xyz({{0, 0, 0}});
  file.viewpoint = "1.5 -2 3 0.5 0.5 -0.5 0.5";
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->cloud.viewpoint.has_value());
  EXPECT_EQ(r->cloud.viewpoint->origin, Eigen::Vector3d(1.5, -2, 3));
  EXPECT_EQ(r->cloud.viewpoint->orientation.coeffs(), Eigen::Vector4d(0.5, -0.5, 0.5, 0.5));
}

TEST_P(PcdEncodingTest, MissingViewpointLeavesItUnset) {
  PcdFile file = Xyz({{0, 0, 0}});
  file.viewpoint.reset();
  absl::StatusOr<ReadResult> r = ParsePcd(Write(file, GetParam()), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->cloud.viewpoint.has_value());
}

TEST_P(PcdEncodingTest, DegenerateCloudsReadFine) {
  const std::vector<std::vector<std::vector<double>>> clouds = {
      {{1, 2, 3}},                                      // one point
      {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}, {1, 2, 3}},     // all identical
      {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {-3, -3, -3}},  // all collinear
      {},                                               // none
  };
  for (const auto& rows : clouds) {
    absl::StatusOr<ReadResult> r = ParsePcd(Write(Xyz(rows), GetParam()), {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->cloud.size(), rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(r->cloud.positions[i], Eigen::Vector3f(rows[i][0], rows[i][1], rows[i][2]));
    }
  }
}

TEST_P(PcdEncodingTest, MorePointsThanTheLimitIsResourceExhausted) {
  const std::string bytes = Write(Xyz({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}), GetParam());
  EXPECT_EQ(Code(bytes, Limit(2)), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(Code(bytes, Limit(3)), absl::StatusCode::kOk);
}

TEST_P(PcdEncodingTest, EveryTruncationFailsCleanly) {
  PcdFile file = Xyz({{1, 2, 3, 0x00102030}, {4, 5, 6, 0x00405060}, {7, 8, 9, 0x00708090}});
  file.fields.push_back({"rgb", 4, 'F'});
  const std::string bytes = Write(file, GetParam());
  const size_t header = Header(file, GetParam()).size();
  const size_t data_line = bytes.rfind("DATA ", header);
  for (size_t n = 0; n < bytes.size(); ++n) {
    const absl::StatusCode code = Code(bytes.substr(0, n));
    if (n < data_line) {
      EXPECT_EQ(code, absl::StatusCode::kInvalidArgument) << n;  // no DATA line
    } else if (n < header) {
      // A cut-off DATA line is unknown, or a known one with an empty body.
      EXPECT_TRUE(code == absl::StatusCode::kInvalidArgument || code == absl::StatusCode::kDataLoss)
          << n;
    } else if (GetParam() == "ascii") {
      // Cutting the last number short can leave a shorter number.
      EXPECT_TRUE(code == absl::StatusCode::kDataLoss || code == absl::StatusCode::kOk) << n;
    } else {
      EXPECT_EQ(code, absl::StatusCode::kDataLoss) << n;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Header variants.

TEST(PcdHeaderTest, OldHeadersWithoutCountWidthHeightOrViewpointRead) {
  for (const std::string version : {".7", "0.6", "0.5"}) {
    const std::string bytes = absl::StrCat("VERSION ", version,
                                           "\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\n"
                                           "DATA ascii\n1 2 3\n4 5 6\n");
    absl::StatusOr<ReadResult> r = ParsePcd(bytes, {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->cloud.size(), 2u);
    EXPECT_FALSE(r->cloud.viewpoint.has_value());
  }
}

TEST(PcdHeaderTest, SizeAndTypeDefaultToFloatAndColumnsMeansFields) {
  absl::StatusOr<ReadResult> r = ParsePcd(
      "COLUMNS x y z\nPOINTS 1\nDATA binary\n" + std::string("\0\0\x80?\0\0\0@\0\0@@", 12), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions[0], Eigen::Vector3f(1, 2, 3));
}

TEST(PcdHeaderTest, CommentsBlankLinesCrLfAndAnyLineOrderAreAccepted) {
  const std::string bytes =
      "# .PCD v0.7\r\n\r\nVERSION 0.7\r\n# a comment\r\nTYPE F F F\r\nFIELDS x y z\r\n"
      "SIZE 4 4 4\r\nPOINTS 1\r\nWIDTH 1\r\nDATA ascii\r\n1 2 3\r\n";
  absl::StatusOr<ReadResult> r = ParsePcd(bytes, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions[0], Eigen::Vector3f(1, 2, 3));
}

TEST(PcdHeaderTest, PointsDefaultsToWidthTimesHeight) {
  absl::StatusOr<ReadResult> r =
      ParsePcd("FIELDS x y z\nWIDTH 2\nHEIGHT 2\nDATA ascii\n1 2 3\n4 5 6\nnan 0 0\n7 8 9\n", {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.size(), 3u);
  EXPECT_EQ(r->dropped, 1u);
}

TEST(PcdHeaderTest, BadHeadersAreInvalidArgumentNamingTheLine) {
  const std::string fields = "FIELDS x y z\n";
  const std::string tail = "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const struct {
    std::string bytes;
    std::string message;
  } cases[] = {
      {fields + "SIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA zip\n", "line 6: unknown DATA"},
      {fields + "SIZE 4 4\n" + tail, "line 2: SIZE lists 2 values but FIELDS"},
      {fields + "TYPE F F F F\n" + tail, "line 2: TYPE lists 4 values"},
      {fields + "COUNT 1 1\n" + tail, "line 2: COUNT lists 2"},
      {fields + "COUNT 1 0 1\n" + tail, "line 2: COUNT '0'"},
      {fields + "SIZE 4 2 4\nTYPE F F F\n" + tail, "has TYPE F and SIZE 2"},
      {fields + "SIZE 4 3 4\n" + tail, "line 2: SIZE '3'"},
      {fields + "TYPE F D F\n" + tail, "line 2: TYPE 'D'"},
      {fields + "WIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n", "line 4: POINTS 3 differs"},
      {fields + "WIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 0\nDATA binary\n", "differs"},
      {fields + "HEIGHT 2\nPOINTS 2\nDATA ascii\n", "HEIGHT without a WIDTH"},
      {fields + "WIDTH -1\nDATA ascii\n", "line 2: WIDTH '-1'"},
      {fields + "DATA ascii\n", "no POINTS"},
      {"SIZE 4 4 4\n" + tail, "no FIELDS"},
      {fields + "WIDTH 1\nPOINTS 1\n", "line 4: the file ends without a DATA line"},
      {"VERSION 0.8\n" + fields + tail, "line 1: unsupported VERSION"},
      {fields + "VIEWPOINT 0 0 0 1 0 0\n" + tail, "line 2: VIEWPOINT takes 7"},
      {fields + "VIEWPOINT 0 0 0 1 0 0 nan\n" + tail, "line 2: VIEWPOINT"},
      {fields + "FIELDS x y z\n" + tail, "line 2: a second FIELDS line (the first is line 1)"},
      {fields + "COLOR 1\n" + tail, "line 2: unknown header line 'COLOR'"},
      {"FIELDS a b c\n" + tail, "line 1: no 'x' field"},
      {"ply\nformat ascii 1.0\n", "line 1: unknown header line 'ply'"},
      {fields + "COUNT 1 1 70000\n" + tail, "line 2: COUNT '70000'"},
      {fields + "POINTS 1\nDATA ascii extra\n", "line 3: DATA takes one value"},
  };
  for (const auto& c : cases) {
    const absl::Status s = ParsePcd(c.bytes, {}).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.bytes << s;
    EXPECT_THAT(s.message(), HasSubstr(c.message)) << c.bytes;
  }
}

TEST(PcdHeaderTest, EmptyFileIsInvalidArgument) {
  EXPECT_EQ(Code(""), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParsePointCloud("", "empty.pcd").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParsePointCloud("", "empty.pcd", PcdFormat()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Bodies.

TEST(PcdBodyTest, BinaryCompressedIsFieldMajor) {
  // Two points (1, 3, 5) and (2, 4, 6): all x, then all y, then all z.
  std::string body;
  for (float v : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f}) Append(body, v);
  const std::string bytes =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\n"
      "DATA binary_compressed\n" +
      Compress(body);
  absl::StatusOr<ReadResult> r = ParsePcd(bytes, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->cloud.positions, ElementsAre(Eigen::Vector3f(1, 3, 5), Eigen::Vector3f(2, 4, 6)));
}

TEST(PcdBodyTest, CompressedBodyThatKeepsPaddingIsReadToo) {
  PcdFile file = Xyz({{1, 2, 3, 9, 0.5}, {4, 5, 6, 9, 0.75}});
  file.fields.insert(file.fields.begin() + 3, {"_", 4, 'U'});
  file.fields.push_back({"intensity"});
  file.compress_padding = true;
  absl::StatusOr<ReadResult> r = ParsePcd(WriteCompressed(file), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->cloud.positions, ElementsAre(Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(4, 5, 6)));
  EXPECT_THAT(Values(*r, "intensity"), ElementsAre(0.5, 0.75));
}

TEST(PcdBodyTest, BinaryBodyShorterThanPointsIsDataLoss) {
  const std::string bytes = WriteBinary(Xyz({{0, 0, 0}, {1, 1, 1}}));
  const absl::Status s = ParsePcd(bytes.substr(0, bytes.size() - 1), {}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("a binary body of 23 bytes; expected POINTS × point size"));
}

TEST(PcdBodyTest, TrailingBytesAfterABinaryBodyAreIgnored) {
  EXPECT_EQ(Code(WriteBinary(Xyz({{0, 0, 0}})) + "junk"), absl::StatusCode::kOk);
}

TEST(PcdBodyTest, HugePointCountsFailBeforeAllocating) {
  const std::string head =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\n"
      "HEIGHT 4000000000\nPOINTS 16000000000000000000\nDATA ";
  EXPECT_EQ(Code(head + "binary\n" + std::string(100, '\0')), absl::StatusCode::kDataLoss);
  EXPECT_EQ(Code(head + "ascii\n1 2 3\n"), absl::StatusCode::kDataLoss);
  EXPECT_EQ(Code(head + "binary_compressed\n" + Compress(std::string(120, '\0'))),
            absl::StatusCode::kDataLoss);
  // A consistent size claim that the stream is far too short to produce.
  std::string claim;
  Append(claim, uint32_t{8});
  Append(claim, uint32_t{4'000'000'000u - 4'000'000'000u % 12});
  claim += std::string(8, '\0');
  const std::string consistent =
      absl::StrCat("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH ", 4'000'000'000u / 12, "\nPOINTS ",
                   4'000'000'000u / 12, "\nDATA binary_compressed\n");
  const absl::Status s = ParsePcd(consistent + claim, {}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("cannot decompress"));
}

TEST(PcdBodyTest, CompressedSizeErrorsAreDataLoss) {
  const PcdFile file = Xyz({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});
  const std::string header = Header(file, "binary_compressed");
  const std::string body = FieldMajorBody(file);
  const std::string good = Compress(body);
  ASSERT_EQ(Code(header + good), absl::StatusCode::kOk);

  std::string wrong_size = good;  // claims one point less than POINTS
  const uint32_t smaller = body.size() - 12;
  std::memcpy(wrong_size.data() + 4, &smaller, 4);
  EXPECT_THAT(ParsePcd(header + wrong_size, {}).status().message(),
              HasSubstr("uncompressed size 24; expected POINTS × bytes per point = 3 × 12"));

  std::string too_long = good;  // a stream that runs past the end of the file
  const uint32_t longer = good.size();
  std::memcpy(too_long.data(), &longer, 4);
  EXPECT_EQ(Code(header + too_long), absl::StatusCode::kDataLoss);

  EXPECT_EQ(Code(header + good.substr(0, 6)), absl::StatusCode::kDataLoss);  // no size header
  EXPECT_EQ(Code(header), absl::StatusCode::kDataLoss);
}

TEST(PcdBodyTest, CorruptLzfStreamIsDataLoss) {
  const PcdFile file = Xyz({{0, 0, 0}, {1, 1, 1}});
  const std::string header = Header(file, "binary_compressed");
  // A back reference before the start of the output: what a corrupt stream typically holds.
  std::string stream;
  Append(stream, uint32_t{4});
  Append(stream, uint32_t{24});
  stream += std::string("\x20\x05\x20\x05", 4);
  const absl::Status s = ParsePcd(header + stream, {}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("corrupt LZF stream"));

  // A valid stream that decompresses to fewer bytes than it claims.
  std::string shorter = Compress(std::string(12, 'a'));
  const uint32_t claimed = 24;
  std::memcpy(shorter.data() + 4, &claimed, 4);
  EXPECT_EQ(Code(header + shorter), absl::StatusCode::kDataLoss);
}

TEST(PcdBodyTest, AsciiRowErrorsAreDataLossNamingTheLine) {
  const std::string header = Header(Xyz({{0, 0, 0}, {0, 0, 0}}), "ascii");  // 11 lines
  const struct {
    std::string body;
    std::string message;
  } cases[] = {
      {"1.0 2.0 3.0\n4 5\n", "line 13: 2 values; expected the 3 values"},
      {"1 2 3\n4 5 6 7\n", "line 13: more than the 3 values"},
      {"1.0 2.0 3.0\n", "line 13: the body ends after 1 rows; expected POINTS 2"},
      {"1 2 3\n", "byte 163: an ascii body of 6 bytes cannot hold POINTS 2 rows of 3 values"},
      {"1 2 3\n4 5 6\n7 8 9\n", "line 14: a row beyond the POINTS 2"},
      {"1 2 3\n4 x 6\n", "line 13: value 2 'x' is not a number"},
      {std::string("1 2 3\n4 \0 6\n", 12), "line 13: value 2"},
  };
  for (const auto& c : cases) {
    const absl::Status s = ParsePcd(header + c.body, {}).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss) << c.body << s;
    EXPECT_THAT(s.message(), HasSubstr(c.message)) << c.body;
  }
  EXPECT_EQ(Code(header + "\n1 2 3\n\n  \n+4 5e0 -6\n\n"), absl::StatusCode::kOk);
}

TEST(PcdBodyTest, AsciiNulBytesDoNotHang) {
  const std::string header = Header(Xyz({{0, 0, 0}}), "ascii");
  EXPECT_EQ(Code(header + std::string("1 2 3\0\0\0\n", 9)), absl::StatusCode::kDataLoss);
  EXPECT_EQ(Code(header + std::string("\0 1 2 3\n", 8)), absl::StatusCode::kDataLoss);
}

TEST(PcdReadTest, ReadsAFileFromDisk) {
  const std::string path = ::testing::TempDir() + "/pcd_reader_test.pcd";
  {
    std::ofstream out(path, std::ios::binary);
    out << WriteCompressed(Xyz({{1, 2, 3}, {4, 5, 6}}));
  }
  absl::StatusOr<ReadResult> r = ReadPointCloud(path);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kPcd);
  EXPECT_EQ(r->encoding, "binary_compressed");
  EXPECT_EQ(r->cloud.size(), 2u);
  std::remove(path.c_str());
}

// ---------------------------------------------------------------------------------------------
// Garbage: whatever follows a valid header, or whatever byte is changed, the reader returns a
// status and touches no memory outside the input (run under ASan to see the latter).

void ExpectCleanFailureOrValidCloud(std::string_view bytes) {
  absl::StatusOr<ReadResult> r = ParsePcd(bytes, Limit(1'000'000));
  if (r.ok()) {
    EXPECT_TRUE(r->cloud.Validate().ok());
    return;
  }
  const absl::StatusCode code = r.status().code();
  EXPECT_TRUE(code == absl::StatusCode::kInvalidArgument || code == absl::StatusCode::kDataLoss ||
              code == absl::StatusCode::kResourceExhausted)
      << r.status();
}

TEST(PcdGarbageTest, RandomBodiesAfterValidHeaders) {
  std::mt19937_64 rng(20240607);
  PcdFile file = Xyz({});
  file.fields.push_back({"rgb", 4, 'F'});
  file.fields.push_back({"_", 1, 'U', 3});
  file.fields.push_back({"label", 2, 'I', 2});
  for (int iteration = 0; iteration < 600; ++iteration) {
    file.width = rng() % 50;
    file.height = 1 + rng() % 3;
    const std::string header =
        Header(file, std::array{"ascii", "binary", "binary_compressed"}[iteration % 3]);
    std::string body(rng() % 2000, '\0');
    const bool text = rng() % 2 == 0;
    for (char& c : body) c = text ? " 0123456789.-e\nnan"[rng() % 18] : static_cast<char>(rng());
    if (iteration % 3 == 2 && !body.empty() && rng() % 2 == 0) {
      // A plausible size header, so that the stream itself gets decoded.
      const uint32_t compressed = body.size() - std::min<size_t>(body.size(), 8);
      const uint32_t uncompressed = file.width * file.height * 20;
      std::string sizes;
      Append(sizes, compressed);
      Append(sizes, uncompressed);
      body.replace(0, std::min<size_t>(body.size(), 8), sizes);
    }
    ExpectCleanFailureOrValidCloud(header + body);
  }
}

TEST(PcdGarbageTest, RandomByteChangesOfValidFiles) {
  std::mt19937_64 rng(77);
  PcdFile file = Xyz({});
  file.fields.push_back({"rgb", 4, 'F'});
  file.fields.push_back({"intensity", 8, 'F'});
  for (int i = 0; i < 40; ++i) {
    file.rows.push_back({i * 0.5, -i * 0.25, 1.0 * i, 0x00102030, i * 1.0});
  }
  for (const char* encoding : {"ascii", "binary", "binary_compressed"}) {
    const std::string good = Write(file, encoding);
    for (int iteration = 0; iteration < 400; ++iteration) {
      std::string bad = good;
      for (int k = 1 + rng() % 4; k > 0; --k) bad[rng() % bad.size()] = static_cast<char>(rng());
      ExpectCleanFailureOrValidCloud(bad.substr(0, bad.size() - rng() % 3));
    }
  }
}

}  // namespace
}  // namespace primesh::io
