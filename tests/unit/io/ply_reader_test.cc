// ParsePly: every encoding, scalar type and property order; unknown elements and lists skipped;
// each kind of bad input rejected with the right code and position, and no input crashes it.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/io/read.h"
#include "tests/testing/cloud_expectations.h"

namespace primesh::io {
namespace {

using ::primesh::testing::ExpectPositions;

using ::testing::HasSubstr;

constexpr std::string_view kEncodings[] = {"ascii", "binary_little_endian", "binary_big_endian"};

// One property of a test file; `count_type` set makes it a list whose row values are the length
// followed by the items.
struct Prop {
  std::string type;
  std::string name;
  std::string count_type{};  // a default, so that designated initialisers may leave it out
};

struct Element {
  std::string name;
  std::vector<Prop> props;
  std::vector<std::vector<double>> rows;
  // The count the header declares; -1 = rows.size().
  int64_t declared = -1;
};

template <typename T>
void Put(std::string& out, double v, std::endian order) {
  T value = static_cast<T>(v);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (order != std::endian::native) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

void PutTyped(std::string& out, std::string_view type, double v, std::endian order) {
  if (type == "char" || type == "int8") return Put<int8_t>(out, v, order);
  if (type == "uchar" || type == "uint8") return Put<uint8_t>(out, v, order);
  if (type == "short" || type == "int16") return Put<int16_t>(out, v, order);
  if (type == "ushort" || type == "uint16") return Put<uint16_t>(out, v, order);
  if (type == "int" || type == "int32") return Put<int32_t>(out, v, order);
  if (type == "uint" || type == "uint32") return Put<uint32_t>(out, v, order);
  if (type == "float" || type == "float32") return Put<float>(out, v, order);
  if (type == "double" || type == "float64") return Put<double>(out, v, order);
  ADD_FAILURE() << "unknown test type " << type;
}

std::string Ascii(double v) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, end);
}

// A test-local PLY writer, independent of the library's, for every encoding.
std::string MakePly(std::string_view encoding, const std::vector<Element>& elements,
                    std::string_view extra_header = "") {
  std::string out = "ply\nformat " + std::string(encoding) + " 1.0\n" + std::string(extra_header);
  for (const Element& e : elements) {
    out += "element " + e.name + " " +
           std::to_string(e.declared >= 0 ? e.declared : static_cast<int64_t>(e.rows.size())) +
           "\n";
    for (const Prop& p : e.props) {
      out += p.count_type.empty()
                 ? "property " + p.type + " " + p.name + "\n"
                 : "property list " + p.count_type + " " + p.type + " " + p.name + "\n";
    }
  }
  out += "end_header\n";
  const std::endian order =
      encoding == "binary_big_endian" ? std::endian::big : std::endian::little;
  for (const Element& e : elements) {
    for (const std::vector<double>& row : e.rows) {
      size_t k = 0;
      std::string line;
      for (const Prop& p : e.props) {
        size_t items = 1;
        if (!p.count_type.empty()) {
          items = static_cast<size_t>(std::max(0.0, row.at(k)));  // a negative length: none
          if (encoding == "ascii") {
            line += Ascii(row.at(k)) + " ";
          } else {
            PutTyped(out, p.count_type, row.at(k), order);
          }
          ++k;
        }
        for (size_t i = 0; i < items; ++i, ++k) {
          if (encoding == "ascii") {
            line += Ascii(row.at(k)) + " ";
          } else {
            PutTyped(out, p.type, row.at(k), order);
          }
        }
      }
      if (encoding == "ascii") out += line + "\n";
    }
  }
  return out;
}

Element Vertices(std::vector<std::vector<double>> rows, std::string type = "float") {
  return {"vertex", {{type, "x"}, {type, "y"}, {type, "z"}}, std::move(rows)};
}

// A face element whose rows are triangles: 3, a, b, c.
Element Faces(int count) {
  Element faces{"face", {{"int", "vertex_indices", "uchar"}}, {}};
  for (int i = 0; i < count; ++i) faces.rows.push_back({3, 0, 1, double(i % 2 + 2)});
  return faces;
}

ReadOptions Limit(uint64_t max_points) {
  ReadOptions options;
  options.max_points = max_points;
  return options;
}

class PlyEncodingTest : public ::testing::TestWithParam<std::string_view> {};

INSTANTIATE_TEST_SUITE_P(Encodings, PlyEncodingTest, ::testing::ValuesIn(kEncodings),
                         [](const auto& info) { return std::string(info.param); });

TEST_P(PlyEncodingTest, ReadsPositionsExactly) {
  const std::vector<std::vector<double>> rows = {
      {0, 0, 0}, {1.5, -2.25, 3.125}, {1e-7, 12345.678, -0.1}, {3e38, -3e38, 1e-38}};
  absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {Vertices(rows)}), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, rows);
  EXPECT_EQ(r->format, Format::kPly);
  EXPECT_EQ(r->encoding, GetParam());
  EXPECT_EQ(r->dropped, 0u);
  EXPECT_THAT(r->attributes, ::testing::ElementsAre("x", "y", "z"));
  EXPECT_TRUE(r->cloud.attributes.empty());
  EXPECT_FALSE(r->cloud.has_normals());
  EXPECT_FALSE(r->cloud.has_colors());
  EXPECT_TRUE(r->cloud.Validate().ok());
}

TEST_P(PlyEncodingTest, ReadsEveryScalarTypeExactly) {
  struct Case {
    std::string type;
    std::vector<double> values;
  };
  const std::vector<Case> cases = {
      {"char", {-128, 127, 0}},
      {"uchar", {0, 255, 7}},
      {"short", {-32768, 32767, -1}},
      {"ushort", {0, 65535, 1}},
      {"int", {-2147483648.0, 2147483647.0, -5}},
      {"uint", {0, 4294967295.0, 3}},
      {"float", {-1.5f, 3.4e38f, 1e-45f}},
      {"double", {-1e300, 0.1, 5e-324}},
      {"int8", {-128, 127, 1}},
      {"uint8", {0, 255, 2}},
      {"int16", {-32768, 32767, 3}},
      {"uint16", {0, 65535, 4}},
      {"int32", {-2147483648.0, 2147483647.0, 5}},
      {"uint32", {0, 4294967295.0, 6}},
      {"float32", {0.25f, -7.0f, 1e30f}},
      {"float64", {1e-300, -0.3, 1e300}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.type);
    Element v{"vertex", {{c.type, "x"}, {"float", "y"}, {"float", "z"}, {c.type, "value"}}, {}};
    for (double value : c.values) v.rows.push_back({std::clamp(value, -1e6, 1e6), 1, 2, value});
    absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {v}), {});
    ASSERT_TRUE(r.ok()) << r.status();
    const cloud::ScalarAttribute* value = r->cloud.FindAttribute("value");
    ASSERT_NE(value, nullptr);
    EXPECT_EQ(value->values, c.values);
    for (size_t i = 0; i < c.values.size(); ++i) {
      EXPECT_EQ(r->cloud.positions[i].x(), static_cast<float>(std::clamp(c.values[i], -1e6, 1e6)));
    }
  }
}

TEST_P(PlyEncodingTest, AcceptsAnyPropertyOrder) {
  const std::map<std::string, double> value = {{"intensity", 0.5}, {"x", 1}, {"y", 2}, {"z", 3}};
  std::vector<std::string> names = {"intensity", "x", "y", "z"};
  int permutations = 0;
  do {
    SCOPED_TRACE(names[0] + names[1] + names[2] + names[3]);
    Element v{"vertex", {}, {{}}};
    for (const std::string& n : names) {
      v.props.push_back({n == "intensity" ? "double" : "float", n});
      v.rows[0].push_back(value.at(n));
    }
    absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {v}), {});
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectPositions(r->cloud, {{1, 2, 3}});
    ASSERT_NE(r->cloud.FindAttribute("intensity"), nullptr);
    EXPECT_EQ(r->cloud.FindAttribute("intensity")->values, std::vector<double>{0.5});
    EXPECT_EQ(r->attributes, names);
    ++permutations;
  } while (std::next_permutation(names.begin(), names.end()));
  EXPECT_EQ(permutations, 24);
}

TEST_P(PlyEncodingTest, KeepsNormalsColorsAndExtraAttributesByName) {
  Element v{"vertex",
            {{"float", "x"},
             {"float", "y"},
             {"float", "z"},
             {"float", "nx"},
             {"float", "ny"},
             {"float", "nz"},
             {"uchar", "red"},
             {"uchar", "green"},
             {"uchar", "blue"},
             {"float", "confidence"},
             {"ushort", "scan_id"}},
            {{1, 2, 3, 0, 0, 1, 255, 128, 0, 0.75, 12}, {4, 5, 6, 1, 0, 0, 1, 2, 3, 0.5, 65535}}};
  absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {v}), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
  ASSERT_TRUE(r->cloud.has_normals());
  EXPECT_EQ(r->cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(r->cloud.normals[1], Eigen::Vector3f(1, 0, 0));
  ASSERT_TRUE(r->cloud.has_colors());
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{255, 128, 0}));
  EXPECT_EQ(r->cloud.colors[1], (std::array<uint8_t, 3>{1, 2, 3}));
  ASSERT_EQ(r->cloud.attributes.size(), 2u);
  EXPECT_EQ(r->cloud.attributes[0].name, "confidence");
  EXPECT_EQ(r->cloud.attributes[0].values, (std::vector<double>{0.75, 0.5}));
  EXPECT_EQ(r->cloud.attributes[1].name, "scan_id");
  EXPECT_EQ(r->cloud.attributes[1].values, (std::vector<double>{12, 65535}));
  EXPECT_TRUE(r->cloud.Validate().ok());
}

TEST_P(PlyEncodingTest, SkipsUnknownElementsBeforeAndAfterTheVertices) {
  const std::vector<std::vector<double>> rows = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  Element edges{
      "edge", {{"int", "vertex1"}, {"int", "vertex2"}, {"uchar", "flag"}}, {{0, 1, 1}, {1, 2, 0}}};
  Element material{"material",
                   {{"uchar", "ambient_red"}, {"float", "weights", "ushort"}},
                   {{10, 2, 0.5, 0.25}, {20, 0}, {30, 1, 4}}};
  const std::string ply =
      MakePly(GetParam(), {Faces(5), material, Vertices(rows), Faces(7), edges});
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, rows);
  EXPECT_THAT(r->attributes, ::testing::ElementsAre("x", "y", "z"));
}

TEST_P(PlyEncodingTest, SkipsListPropertiesInsideTheVertexElement) {
  Element v{"vertex",
            {{"float", "x"},
             {"int", "neighbours", "uchar"},
             {"float", "y"},
             {"double", "z"},
             {"float", "tags", "int"}},
            {{1, 2, 7, 8, 2, 3, 0}, {4, 0, 5, 6, 3, 0.5, 0.25, 0.125}}};
  absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {v, Faces(2)}), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
  EXPECT_THAT(r->attributes, ::testing::ElementsAre("x", "y", "z"));
}

TEST_P(PlyEncodingTest, IgnoresCommentsObjInfoAndBlankHeaderLines) {
  const std::string ply = MakePly(GetParam(), {Vertices({{1, 2, 3}})},
                                  "comment made by a scanner\nobj_info vertices 1\n\ncomment   \n");
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}});
}

TEST_P(PlyEncodingTest, AcceptsCrlfHeaderLines) {
  std::string ply = MakePly(GetParam(), {Vertices({{1, 2, 3}, {4, 5, 6}})}, "comment x\n");
  const size_t end = ply.find("end_header\n") + std::string("end_header\n").size();
  std::string header = ply.substr(0, end), body = ply.substr(end);
  std::string crlf;
  for (char c : header) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  if (GetParam() == "ascii") {
    std::string body_crlf;
    for (char c : body) body_crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    body = body_crlf;
  }
  absl::StatusOr<ReadResult> r = ParsePly(crlf + body, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
}

TEST_P(PlyEncodingTest, DropsAndCountsNonFinitePoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Element v = Vertices({{1, 2, 3}, {nan, 0, 0}, {0, inf, 0}, {0, 0, -inf}, {4, 5, 6}});
  v.props.push_back({"float", "intensity"});
  for (size_t i = 0; i < v.rows.size(); ++i) v.rows[i].push_back(double(i));
  absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {v}), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
  EXPECT_EQ(r->dropped, 3u);
  EXPECT_EQ(r->cloud.FindAttribute("intensity")->values, (std::vector<double>{0, 4}));
}

TEST_P(PlyEncodingTest, ReadsDegenerateClouds) {
  const std::vector<std::vector<std::vector<double>>> clouds = {
      {{0.5, 0.5, 0.5}},                                              // one point
      {{2, 2, 2}, {2, 2, 2}, {2, 2, 2}, {2, 2, 2}},                   // all identical
      {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {-3, -3, -3}, {10, 10, 10}},  // collinear
      {},                                                             // empty
  };
  for (const auto& rows : clouds) {
    absl::StatusOr<ReadResult> r = ParsePly(MakePly(GetParam(), {Vertices(rows)}), {});
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectPositions(r->cloud, rows);
  }
}

TEST_P(PlyEncodingTest, TruncatedBodyIsDataLoss) {
  const std::string ply = MakePly(GetParam(), {Vertices({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}})});
  const size_t body = ply.find("end_header\n") + 11;
  for (size_t cut = body; cut < ply.size() - 1; ++cut) {
    absl::StatusOr<ReadResult> r = ParsePly(std::string_view(ply).substr(0, cut), {});
    if (GetParam() == "ascii") {
      // A cut inside the last number leaves a valid, shorter number; one inside the last row
      // leaves a row too short.
      if (!r.ok()) {
        EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
      }
      continue;
    }
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
    EXPECT_THAT(r.status().message(), HasSubstr("of 3 vertices")) << r.status();
  }
}

TEST(PlyReaderTest, TruncatedBinaryBodyNamesTheByteAndTheVerticesRead) {
  std::string ply = MakePly("binary_little_endian", {Vertices({{1, 2, 3}, {4, 5, 6}})});
  ply.resize(ply.size() - 1);
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("byte " + std::to_string(ply.size()) +
                                              ": the body ends after 1 of 2 "
                                              "vertices"));
}

TEST(PlyReaderTest, AsciiWithFewerRowsThanDeclaredIsDataLoss) {
  Element v = Vertices({{1, 2, 3}, {4, 5, 6}});
  v.declared = 3;
  absl::StatusOr<ReadResult> r = ParsePly(MakePly("ascii", {v}), {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 9: the body ends after 2 of 3 vertices"));
}

TEST(PlyReaderTest, TruncatedElementAfterTheVerticesIsDataLoss) {
  for (std::string_view encoding : kEncodings) {
    Element faces = Faces(4);
    faces.declared = 5;
    absl::StatusOr<ReadResult> r = ParsePly(MakePly(encoding, {Vertices({{1, 2, 3}}), faces}), {});
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << encoding;
    EXPECT_THAT(r.status().message(), HasSubstr("after 4 of 5 'face' elements")) << encoding;
  }
}

TEST(PlyReaderTest, AsciiRowWithTheWrongNumberOfValuesIsDataLoss) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  absl::StatusOr<ReadResult> r = ParsePly(header + "1 2 3\n4 5\n", {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 9: expected 3 numbers, found 2"));

  r = ParsePly(header + "1 2 3\n4 5 6 7 8\n", {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 9: expected 3 numbers, found 5"));
}

TEST(PlyReaderTest, AsciiRowWithNulBytesIsDataLoss) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (const std::string& row : {std::string("1 2 3 4\0 5\n", 11), std::string("1 \0 3\n", 6),
                                 std::string("1 2 3\0\0\n", 8)}) {
    absl::StatusOr<ReadResult> r = ParsePly(header + row, {});
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
  }
}

TEST(PlyReaderTest, AsciiValueThatIsNotANumberIsDataLoss) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n4 abc 6\n";
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 9, column 2: 'abc' is not a number"));
}

TEST(PlyReaderTest, AsciiListLengthMustBeANonNegativeInteger) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty list uchar int n\nend_header\n";
  for (std::string_view bad : {"-1", "1.5", "nan"}) {
    absl::StatusOr<ReadResult> r = ParsePly(header + "1 2 3 " + std::string(bad) + " 4\n", {});
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << bad;
    EXPECT_THAT(r.status().message(), HasSubstr("line 9, column 4")) << r.status();
  }
  absl::StatusOr<ReadResult> r = ParsePly(header + "1 2 3 3 4 5\n", {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("expected 7 numbers, found 6"));
}

TEST(PlyReaderTest, NegativeBinaryListLengthIsDataLoss) {
  Element faces{"face", {{"int", "vertex_indices", "char"}}, {{-2}}};
  absl::StatusOr<ReadResult> r =
      ParsePly(MakePly("binary_little_endian", {Vertices({{1, 2, 3}}), faces}), {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("negative length -2"));
}

struct BadHeader {
  std::string name;
  std::string ply;
  std::string message;
};

class PlyBadHeaderTest : public ::testing::TestWithParam<BadHeader> {};

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";

INSTANTIATE_TEST_SUITE_P(
    Headers, PlyBadHeaderTest,
    ::testing::Values(
        BadHeader{"Empty", "", "line 1: expected the PLY magic 'ply'; the file is empty"},
        BadHeader{"WrongMagic", "plyx\nformat ascii 1.0\nend_header\n",
                  "line 1: expected the PLY magic 'ply', found 'plyx'"},
        BadHeader{"BinaryJunk", std::string("\x89PNG\r\n\x1a\n\0\0", 10),
                  "line 1: expected the PLY magic"},
        BadHeader{"MissingEndHeader", "ply\nformat ascii 1.0\nelement vertex 1\n" + kXyz,
                  "line 7: expected 'end_header'"},
        BadHeader{"MissingFormat", "ply\nelement vertex 0\n" + kXyz + "end_header\n",
                  "line 6: expected a 'format' line"},
        BadHeader{"UnknownEncoding", "ply\nformat binary 1.0\n",
                  "line 2: expected the encoding 'ascii', 'binary_little_endian' or "
                  "'binary_big_endian', found 'binary'"},
        BadHeader{"TwoFormats", "ply\nformat ascii 1.0\nformat ascii 1.0\n",
                  "line 3: expected one 'format' line"},
        BadHeader{"FormatWithoutVersion", "ply\nformat ascii\n", "line 2: expected 'format"},
        BadHeader{"NegativeCount", "ply\nformat ascii 1.0\nelement vertex -5\n",
                  "line 3: expected a non-negative element count, found '-5'"},
        BadHeader{"CountTooLarge", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999\n",
                  "line 3: expected a non-negative element count"},
        BadHeader{"PropertyBeforeElement", "ply\nformat ascii 1.0\nproperty float x\n",
                  "line 3: expected an 'element' line before the first 'property'"},
        BadHeader{"UnknownType", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n",
                  "line 4: expected a property type"},
        BadHeader{"FloatListCount",
                  "ply\nformat ascii 1.0\nelement face 1\nproperty list float int v\n",
                  "line 4: expected an integer type for the list count, found 'float'"},
        BadHeader{"ShortList", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar v\n",
                  "line 4: expected 'property list"},
        BadHeader{"UnknownKeyword", "ply\nformat ascii 1.0\nelemnt vertex 1\n",
                  "line 3: expected 'format', 'element', 'property', 'comment', 'obj_info' or "
                  "'end_header', found 'elemnt'"},
        BadHeader{"NoVertexElement",
                  "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int v\nend_header\n",
                  "line 5: expected a 'vertex' element"},
        BadHeader{"TwoVertexElements",
                  "ply\nformat ascii 1.0\nelement vertex 0\n" + kXyz + "element vertex 0\n" + kXyz +
                      "end_header\n",
                  "line 7: expected one 'vertex' element, found a second"},
        BadHeader{"NoZ",
                  "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                  "property list uchar float z\nend_header\n",
                  "line 3: element 'vertex': no 'z' field"}),
    [](const auto& info) { return info.param.name; });

TEST_P(PlyBadHeaderTest, IsInvalidArgumentNamingTheLine) {
  absl::StatusOr<ReadResult> r = ParsePly(GetParam().ply, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  EXPECT_THAT(r.status().message(), HasSubstr(GetParam().message));
}

TEST(PlyReaderTest, TooManyPointsFailsBeforeTheBodyIsRead) {
  // The body is missing entirely: the limit is checked on the header's count.
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000\n" + kXyz + "end_header\n";
  absl::StatusOr<ReadResult> r = ParsePly(ply, Limit(999));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted) << r.status();
  r = ParsePly(ply, Limit(1000));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
}

TEST(PlyReaderTest, HugeCountWithASmallBodyAllocatesNothing) {
  // Reserving 10^15 points would abort with bad_alloc: the counts must be checked against the
  // bytes first.
  for (std::string_view encoding : kEncodings) {
    for (const char* type : {"float", "double"}) {
      std::string ply = "ply\nformat " + std::string(encoding) +
                        " 1.0\nelement vertex 1000000000000000\nproperty " + type +
                        " x\nproperty " + type + " y\nproperty " + type + " z\n" +
                        "property list uchar int n\nend_header\n";
      ply += std::string(64, encoding == "ascii" ? ' ' : '\0');
      absl::StatusOr<ReadResult> r = ParsePly(ply, Limit(uint64_t{1} << 62));
      EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << encoding << r.status();
      ply.replace(ply.find("property list uchar int n\n"), 26, "");
      r = ParsePly(ply, Limit(uint64_t{1} << 62));
      EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << encoding << r.status();
    }
  }
  // The same for an element that is skipped, lists or not.
  std::string ply =
      "ply\nformat binary_big_endian 1.0\nelement face 18446744073709551615\n"
      "property list uint int v\nelement edge 18446744073709551615\nproperty int a\n"
      "element vertex 0\n" +
      kXyz + "end_header\n" + std::string(64, '\0');
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
}

TEST(PlyReaderTest, ElementWithoutPropertiesTakesNoBytes) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\n"
      "element vertex 1\n" +
      kXyz + "end_header\n";
  Put<float>(ply, 1, std::endian::little);
  Put<float>(ply, 2, std::endian::little);
  Put<float>(ply, 3, std::endian::little);
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}});
}

TEST(PlyReaderTest, MaxPointsAppliesToTheHeaderCount) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string ply =
      MakePly("binary_little_endian", {Vertices({{nan, 0, 0}, {1, 2, 3}, {4, 5, 6}})});
  absl::StatusOr<ReadResult> r = ParsePly(ply, Limit(3));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.size(), 2u);
  EXPECT_EQ(ParsePly(ply, Limit(2)).status().code(), absl::StatusCode::kResourceExhausted);
}

TEST(PlyReaderTest, IgnoresBytesAfterTheLastElement) {
  const std::string ply = MakePly("binary_little_endian", {Vertices({{1, 2, 3}})}) + "trailing";
  absl::StatusOr<ReadResult> r = ParsePly(ply, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}});
}

bool IsExpectedFailure(const absl::Status& s) {
  return s.code() == absl::StatusCode::kInvalidArgument ||
         s.code() == absl::StatusCode::kDataLoss ||
         s.code() == absl::StatusCode::kResourceExhausted;
}

TEST(PlyReaderTest, SurvivesRandomBodiesAfterValidHeaders) {
  std::mt19937_64 rng(20240611);
  const std::vector<std::string> headers = {
      MakePly("binary_little_endian", {Faces(0), Vertices({})}),
      MakePly("binary_big_endian",
              {Element{"vertex",
                       {{"double", "x"}, {"int", "n", "uint"}, {"float", "y"}, {"short", "z"}},
                       {}},
               Faces(0)}),
      MakePly("ascii", {Faces(0), Vertices({}), Faces(0)}),
  };
  int ok = 0;
  for (int iteration = 0; iteration < 600; ++iteration) {
    std::string ply = headers[iteration % headers.size()];
    // Random counts, huge ones included, then random bytes or random ascii-ish text.
    for (size_t at = ply.find(" 0\n"); at != std::string::npos; at = ply.find(" 0\n", at + 1)) {
      const uint64_t count = rng() % 4 == 0 ? rng() : rng() % 50;
      ply.replace(at, 3, absl::StrCat(" ", count, "\n"));
    }
    const size_t length = rng() % 2000;
    const bool text = rng() % 2 == 0;
    static constexpr char kText[] = "0123456789 .-+e\nnaif\r\t";
    for (size_t i = 0; i < length; ++i) {
      ply += text ? kText[rng() % (sizeof(kText) - 1)] : static_cast<char>(rng());
    }
    absl::StatusOr<ReadResult> r = ParsePly(ply, {});
    if (r.ok()) {
      ++ok;
      EXPECT_TRUE(r->cloud.Validate().ok());
    } else {
      EXPECT_TRUE(IsExpectedFailure(r.status())) << r.status();
    }
  }
  EXPECT_GT(ok, 0);  // some bodies (counts of 0, or enough bytes) are valid
}

TEST(PlyReaderTest, SurvivesRandomlyMutatedFiles) {
  std::mt19937_64 rng(7);
  const std::string original =
      MakePly("binary_little_endian", {Faces(3), Vertices({{1, 2, 3}, {4, 5, 6}}), Faces(2)},
              "comment c\n");
  for (int iteration = 0; iteration < 2000; ++iteration) {
    std::string ply = original;
    const int mutations = 1 + rng() % 4;
    for (int m = 0; m < mutations; ++m) {
      const size_t at = rng() % ply.size();
      switch (rng() % 3) {
        case 0:
          ply[at] = static_cast<char>(rng());
          break;
        case 1:
          ply.erase(at, 1 + rng() % 8);
          break;
        case 2:
          ply.resize(at);
          break;
      }
      if (ply.empty()) break;
    }
    absl::StatusOr<ReadResult> r = ParsePly(ply, {});
    if (!r.ok()) {
      EXPECT_TRUE(IsExpectedFailure(r.status())) << r.status();
    }
  }
}

}  // namespace
}  // namespace primesh::io
