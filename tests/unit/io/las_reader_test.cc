// ParseLas against LAS files written here for every version and point format, then against
// broken ones.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/io/read.h"

namespace primesh::io {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------------
// A test-local LAS writer.

struct LasPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // in file units; stored as integers
  uint16_t intensity = 0;
  int return_number = 1;
  int number_of_returns = 1;
  int classification = 2;
  int scan_angle = 0;  // as stored: degrees (formats 0–5), units of 0.006° (formats 6–10)
  uint8_t user_data = 0;
  uint16_t point_source_id = 0;
  double gps_time = 0;
  std::array<uint16_t, 3> rgb = {0, 0, 0};
  uint16_t nir = 0;
};

struct LasFile {
  int minor = 2;
  int format = 0;
  int extra_bytes = 0;  // after each record's fields
  int vlr_bytes = 0;    // between the header and the points
  Eigen::Vector3d scale = Eigen::Vector3d(0.01, 0.01, 0.01);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  uint8_t format_bits = 0;         // or'ed into the point data format id (0x80: LAZ)
  bool legacy_count_only = false;  // LAS 1.4: fill the 32-bit count instead of the 64-bit one
  std::vector<LasPoint> points;
};

constexpr std::array<int, 11> kFormatSize = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

template <typename T>
void Put(std::string& bytes, size_t offset, T value) {
  if (bytes.size() < offset + sizeof(T)) bytes.resize(offset + sizeof(T), '\0');
  std::memcpy(bytes.data() + offset, &value, sizeof(T));
}

std::string WriteLas(const LasFile& file) {
  const size_t header_size = file.minor == 2 ? 227 : file.minor == 3 ? 235 : 375;
  const size_t record = kFormatSize[file.format] + file.extra_bytes;
  const size_t data_offset = header_size + file.vlr_bytes;
  std::string out(data_offset, '\0');
  out.replace(0, 4, "LASF");
  Put<uint8_t>(out, 24, 1);
  Put<uint8_t>(out, 25, file.minor);
  out.replace(26, 7, "primesh");
  Put<uint16_t>(out, 94, header_size);
  Put<uint32_t>(out, 96, data_offset);
  Put<uint8_t>(out, 104, file.format | file.format_bits);
  Put<uint16_t>(out, 105, record);
  const bool extended = file.format >= 6;
  if (file.minor < 4 || file.legacy_count_only || !extended) {
    Put<uint32_t>(out, 107, file.points.size());
  }
  if (file.minor == 4 && !file.legacy_count_only) Put<uint64_t>(out, 247, file.points.size());
  for (int a = 0; a < 3; ++a) {
    Put<double>(out, 131 + 8 * a, file.scale[a]);
    Put<double>(out, 155 + 8 * a, file.offset[a]);
  }
  const bool has_gps = file.format == 1 || file.format >= 3;
  const int rgb = file.format == 2                                            ? 20
                  : file.format == 3 || file.format == 5                      ? 28
                  : file.format == 7 || file.format == 8 || file.format == 10 ? 30
                                                                              : -1;
  const int nir = file.format == 8 || file.format == 10 ? 36 : -1;
  for (const LasPoint& p : file.points) {
    const size_t r = out.size();
    out.resize(r + record, '\xab');  // extra bytes and waveform fields hold junk
    for (int a = 0; a < 3; ++a) {
      Put<int32_t>(out, r + 4 * a, std::lround((p.xyz[a] - file.offset[a]) / file.scale[a]));
    }
    Put<uint16_t>(out, r + 12, p.intensity);
    if (extended) {
      Put<uint8_t>(out, r + 14, p.return_number | p.number_of_returns << 4);
      Put<uint8_t>(out, r + 15, 0xff);  // flags, not read
      Put<uint8_t>(out, r + 16, p.classification);
      Put<uint8_t>(out, r + 17, p.user_data);
      Put<int16_t>(out, r + 18, p.scan_angle);
      Put<uint16_t>(out, r + 20, p.point_source_id);
      Put<double>(out, r + 22, p.gps_time);
    } else {
      // Bits 6 and 7 (scan direction, edge of flight line) and the classification flags (bits
      // 5–7) set, to check that they are masked off.
      Put<uint8_t>(out, r + 14, p.return_number | p.number_of_returns << 3 | 0xc0);
      Put<uint8_t>(out, r + 15, p.classification | 0xe0);
      Put<int8_t>(out, r + 16, p.scan_angle);
      Put<uint8_t>(out, r + 17, p.user_data);
      Put<uint16_t>(out, r + 18, p.point_source_id);
      if (has_gps) Put<double>(out, r + 20, p.gps_time);
    }
    if (rgb >= 0) {
      for (int c = 0; c < 3; ++c) Put<uint16_t>(out, r + rgb + 2 * c, p.rgb[c]);
    }
    if (nir >= 0) Put<uint16_t>(out, r + nir, p.nir);
  }
  return out;
}

std::vector<LasPoint> SamplePoints(bool wide_colours) {
  std::vector<LasPoint> points;
  for (int i = 0; i < 5; ++i) {
    LasPoint p;
    p.xyz = Eigen::Vector3d(i * 1.25, -i * 0.5, 100 + i * 0.25);
    p.intensity = 1000 * i + 7;
    p.return_number = 1 + i % 3;
    p.number_of_returns = 3;
    p.classification = 2 + i;
    p.scan_angle = -10 + 5 * i;
    p.user_data = 10 + i;
    p.point_source_id = 60000 + i;
    p.gps_time = 123456.789 + i;
    const uint16_t base = wide_colours ? 256 * 40 : 40;
    p.rgb = {static_cast<uint16_t>(base * i), static_cast<uint16_t>(base * (i + 1)),
             static_cast<uint16_t>(wide_colours ? 65535 : 255)};
    p.nir = 40000 + i;
    points.push_back(p);
  }
  return points;
}

std::vector<double> Values(const ReadResult& r, std::string_view name) {
  const cloud::ScalarAttribute* a = r.cloud.FindAttribute(name);
  return a != nullptr ? a->values : std::vector<double>{};
}

ReadOptions Limit(uint64_t max_points) {
  ReadOptions options;
  options.max_points = max_points;
  return options;
}

absl::StatusCode Code(std::string_view bytes, const ReadOptions& options = {}) {
  return ParseLas(bytes, options).status().code();
}

// ---------------------------------------------------------------------------------------------
// Every version and point format.

struct VersionAndFormat {
  int minor;
  int format;
};

void PrintTo(const VersionAndFormat& v, std::ostream* os) {
  *os << "LAS 1." << v.minor << " format " << v.format;
}

class LasFormatTest : public ::testing::TestWithParam<VersionAndFormat> {};

INSTANTIATE_TEST_SUITE_P(
    All, LasFormatTest,
    ::testing::Values(VersionAndFormat{2, 0}, VersionAndFormat{2, 1}, VersionAndFormat{2, 2},
                      VersionAndFormat{2, 3}, VersionAndFormat{3, 4}, VersionAndFormat{3, 5},
                      VersionAndFormat{4, 1}, VersionAndFormat{4, 3}, VersionAndFormat{4, 6},
                      VersionAndFormat{4, 7}, VersionAndFormat{4, 8}, VersionAndFormat{4, 9},
                      VersionAndFormat{4, 10}),
    [](const auto& info) {
      return absl::StrCat("Las1", info.param.minor, "Format", info.param.format);
    });

TEST_P(LasFormatTest, EveryFieldRoundTrips) {
  LasFile file;
  file.minor = GetParam().minor;
  file.format = GetParam().format;
  file.points = SamplePoints(/*wide_colours=*/true);
  absl::StatusOr<ReadResult> r = ParseLas(WriteLas(file), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kLas);
  EXPECT_EQ(r->encoding, absl::StrCat("las1.", file.minor, "/format", file.format));
  EXPECT_EQ(r->dropped, 0u);

  const int f = file.format;
  const bool gps = f == 1 || f >= 3;
  const bool rgb = f == 2 || f == 3 || f == 5 || f == 7 || f == 8 || f == 10;
  const bool nir = f == 8 || f == 10;
  std::vector<std::string> fields = {"x",
                                     "y",
                                     "z",
                                     "intensity",
                                     "return_number",
                                     "number_of_returns",
                                     "classification",
                                     "scan_angle",
                                     "user_data",
                                     "point_source_id"};
  if (gps) fields.push_back("gps_time");
  if (rgb) fields.insert(fields.end(), {"red", "green", "blue"});
  if (nir) fields.push_back("nir");
  EXPECT_THAT(r->attributes, ElementsAreArray(fields));

  ASSERT_EQ(r->cloud.size(), file.points.size());
  EXPECT_EQ(r->cloud.has_colors(), rgb);
  for (size_t i = 0; i < file.points.size(); ++i) {
    const LasPoint& p = file.points[i];
    EXPECT_EQ(r->cloud.positions[i], p.xyz.cast<float>()) << i;
    EXPECT_EQ(Values(*r, "intensity")[i], p.intensity);
    EXPECT_EQ(Values(*r, "return_number")[i], p.return_number);
    EXPECT_EQ(Values(*r, "number_of_returns")[i], p.number_of_returns);
    EXPECT_EQ(Values(*r, "classification")[i], p.classification);
    EXPECT_DOUBLE_EQ(Values(*r, "scan_angle")[i], f >= 6 ? p.scan_angle * 0.006 : p.scan_angle);
    EXPECT_EQ(Values(*r, "user_data")[i], p.user_data);
    EXPECT_EQ(Values(*r, "point_source_id")[i], p.point_source_id);
    if (gps) {
      EXPECT_EQ(Values(*r, "gps_time")[i], p.gps_time);
    }
    if (rgb) {
      const std::array<uint8_t, 3> expected = {static_cast<uint8_t>(p.rgb[0] >> 8),
                                               static_cast<uint8_t>(p.rgb[1] >> 8),
                                               static_cast<uint8_t>(p.rgb[2] >> 8)};
      EXPECT_EQ(r->cloud.colors[i], expected) << i;
    }
    if (nir) {
      EXPECT_EQ(Values(*r, "nir")[i], p.nir);
    }
  }
  if (!gps) {
    EXPECT_EQ(r->cloud.FindAttribute("gps_time"), nullptr);
  }
  if (!nir) {
    EXPECT_EQ(r->cloud.FindAttribute("nir"), nullptr);
  }
  EXPECT_TRUE(r->cloud.Validate().ok());
}

TEST_P(LasFormatTest, ExtraBytesAndVariableLengthRecordsAreSkipped) {
  LasFile file;
  file.minor = GetParam().minor;
  file.format = GetParam().format;
  file.extra_bytes = 13;
  file.vlr_bytes = 54 + 100;
  file.points = SamplePoints(/*wide_colours=*/false);
  absl::StatusOr<ReadResult> r = ParseLas(WriteLas(file), {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->cloud.size(), file.points.size());
  for (size_t i = 0; i < file.points.size(); ++i) {
    EXPECT_EQ(r->cloud.positions[i], file.points[i].xyz.cast<float>()) << i;
    EXPECT_EQ(Values(*r, "point_source_id")[i], file.points[i].point_source_id);
  }
}

TEST_P(LasFormatTest, DegenerateCloudsReadFine) {
  const Eigen::Vector3d p(10, 20, 30), d(1, 2, -1);
  const std::vector<std::vector<Eigen::Vector3d>> clouds = {
      {p},                               // one point
      {p, p, p, p},                      // all identical
      {p, p + d, p + 2 * d, p - 3 * d},  // all collinear
      {},                                // none
  };
  for (const auto& positions : clouds) {
    LasFile file;
    file.minor = GetParam().minor;
    file.format = GetParam().format;
    for (const Eigen::Vector3d& q : positions) file.points.push_back({.xyz = q});
    absl::StatusOr<ReadResult> r = ParseLas(WriteLas(file), {});
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->cloud.size(), positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
      EXPECT_EQ(r->cloud.positions[i], positions[i].cast<float>());
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Coordinates and colours.

TEST(LasReaderTest, ScaleAndOffsetGiveTheKnownCoordinates) {
  LasFile file;
  file.scale = Eigen::Vector3d(0.25, 0.5, 0.125);
  file.offset = Eigen::Vector3d(100, -200, 1000);
  file.points.push_back({.xyz = Eigen::Vector3d(100.75, -199.5, 999.875)});
  file.points.push_back({.xyz = Eigen::Vector3d(-25, 300, 1000)});
  std::string bytes = WriteLas(file);
  // The stored integers, independently of the writer: (100.75 − 100) / 0.25 = 3, …
  int32_t stored[6];
  std::memcpy(stored, bytes.data() + 227, 12);
  std::memcpy(stored + 3, bytes.data() + 227 + 20, 12);
  EXPECT_THAT(stored, ElementsAre(3, 1, -1, -500, 1000, 0));
  absl::StatusOr<ReadResult> r = ParseLas(bytes, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->cloud.positions, ElementsAre(Eigen::Vector3f(100.75f, -199.5f, 999.875f),
                                              Eigen::Vector3f(-25, 300, 1000)));
}

TEST(LasReaderTest, GeoreferencedCoordinatesAreAsCloseAsAFloatAllows) {
  // Positions are floats: at 4 × 10⁶ m their spacing is 0.5 m (a known limitation).
  LasFile file;
  file.scale = Eigen::Vector3d(0.001, 0.001, 0.001);
  file.offset = Eigen::Vector3d(548000, 4176000, 0);
  file.points.push_back({.xyz = Eigen::Vector3d(548875.201, 4176972.964, 171.336)});
  absl::StatusOr<ReadResult> r = ParseLas(WriteLas(file), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->cloud.positions[0].x(), 548875.201, 0.04);
  EXPECT_NEAR(r->cloud.positions[0].y(), 4176972.964, 0.26);
  EXPECT_NEAR(r->cloud.positions[0].z(), 171.336, 1e-5);
}

TEST(LasReaderTest, EightBitColoursAreKeptSixteenBitOnesScaled) {
  LasFile file;
  file.format = 2;
  file.points = {{.rgb = {0, 128, 255}}, {.rgb = {1, 2, 3}}};
  absl::StatusOr<ReadResult> narrow = ParseLas(WriteLas(file), {});
  ASSERT_TRUE(narrow.ok()) << narrow.status();
  using Rgb = std::array<uint8_t, 3>;
  EXPECT_THAT(narrow->cloud.colors, ElementsAre(Rgb{0, 128, 255}, Rgb{1, 2, 3}));

  file.points[1].rgb = {256, 0x8000, 0xffff};  // one value above 255: every colour is scaled
  absl::StatusOr<ReadResult> wide = ParseLas(WriteLas(file), {});
  ASSERT_TRUE(wide.ok()) << wide.status();
  EXPECT_THAT(wide->cloud.colors, ElementsAre(Rgb{0, 0, 0}, Rgb{1, 0x80, 0xff}));
}

TEST(LasReaderTest, Las14CountsFromEitherField) {
  for (bool legacy : {false, true}) {
    LasFile file;
    file.minor = 4;
    file.format = 6;
    file.legacy_count_only = legacy;
    file.points = SamplePoints(false);
    absl::StatusOr<ReadResult> r = ParseLas(WriteLas(file), {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->cloud.size(), file.points.size());
  }
}

TEST(LasReaderTest, ReadsThroughParsePointCloud) {
  LasFile file;
  file.points = SamplePoints(false);
  absl::StatusOr<ReadResult> r = ParsePointCloud(WriteLas(file), "scan.las");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kLas);
  EXPECT_EQ(r->encoding, "las1.2/format0");
}

// ---------------------------------------------------------------------------------------------
// Bad files.

TEST(LasReaderTest, LazCompressedPointsAreUnimplemented) {
  LasFile file;
  file.format = 3;
  file.format_bits = 0x80;
  file.points = SamplePoints(false);
  const absl::Status s = ParseLas(WriteLas(file), {}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kUnimplemented);
  EXPECT_THAT(s.message(), HasSubstr("LAZ"));
  file.format_bits = 0xc0;
  EXPECT_EQ(Code(WriteLas(file)), absl::StatusCode::kUnimplemented);
  file.format_bits = 0x40;  // bit 6 alone is masked off
  EXPECT_EQ(Code(WriteLas(file)), absl::StatusCode::kOk);
}

TEST(LasReaderTest, BadHeadersAreInvalidArgumentNamingTheByte) {
  LasFile file;
  file.format = 1;
  file.points = SamplePoints(false);
  const std::string good = WriteLas(file);
  ASSERT_EQ(Code(good), absl::StatusCode::kOk);
  const struct {
    size_t offset;
    std::string bytes;
    std::string message;
  } cases[] = {
      {0, "LASG", "byte 0: expected the LAS signature 'LASF'"},
      {25, "\x01", "byte 24: unsupported LAS version 1.1; expected 1.2, 1.3 or 1.4"},
      {25, "\x05", "unsupported LAS version 1.5"},
      {24, "\x02", "unsupported LAS version 2.2"},
      {104, "\x0b", "byte 104: unknown point data format 11"},
      {105, std::string("\x1b\x00", 2), "byte 105: point data record length 27; point format 1"},
      {94, std::string("\xe2\x00", 2), "byte 94: header size 226"},
      {96, std::string("\x10\x00\x00\x00", 4), "byte 96: offset to point data 16 lies inside"},
      {131, std::string(8, '\0'), "byte 131: scale factor 0 of X"},
      {163, std::string("\0\0\0\0\0\0\xf8\x7f", 8), "byte 163: offset nan of Y"},
  };
  for (const auto& c : cases) {
    std::string bad = good;
    bad.replace(c.offset, c.bytes.size(), c.bytes);
    const absl::Status s = ParseLas(bad, {}).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.message << ": " << s;
    EXPECT_THAT(s.message(), HasSubstr(c.message));
  }
}

TEST(LasReaderTest, EmptyOrForeignFilesAreInvalidArgument) {
  EXPECT_EQ(Code(""), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Code("LAS"), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Code("ply\nformat ascii 1.0\n"), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParsePointCloud("", "empty.las").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LasReaderTest, TruncatedFilesAreDataLoss) {
  for (int minor : {2, 4}) {
    LasFile file;
    file.minor = minor;
    file.format = 3;
    file.points = SamplePoints(false);
    const std::string good = WriteLas(file);
    const size_t header = minor == 2 ? 227 : 375;
    for (size_t n = 4; n < good.size(); ++n) {
      const absl::Status s = ParseLas(good.substr(0, n), {}).status();
      EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss) << n << s;
      if (n >= header) {
        EXPECT_THAT(s.message(), HasSubstr("run past the end")) << n;
      }
    }
  }
}

TEST(LasReaderTest, PointDataOffsetPastTheEndIsDataLoss) {
  LasFile file;
  std::string bytes = WriteLas(file);
  Put<uint32_t>(bytes, 96, 100000);
  EXPECT_EQ(Code(bytes), absl::StatusCode::kDataLoss);
}

TEST(LasReaderTest, HugePointCountFailsBeforeAllocating) {
  LasFile file;
  file.minor = 4;
  file.format = 6;
  file.points = SamplePoints(false);
  std::string bytes = WriteLas(file);
  Put<uint64_t>(bytes, 247, uint64_t{1} << 60);
  EXPECT_EQ(Code(bytes), absl::StatusCode::kDataLoss);
}

TEST(LasReaderTest, MorePointsThanTheLimitIsResourceExhausted) {
  LasFile file;
  file.points = SamplePoints(false);
  EXPECT_EQ(Code(WriteLas(file), Limit(4)), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(Code(WriteLas(file), Limit(5)), absl::StatusCode::kOk);
}

// Whatever the header bytes or the body hold, the reader returns a status and touches no memory
// outside the input (run under ASan to see the latter).
TEST(LasReaderTest, RandomHeaderBytesAndBodiesFailCleanly) {
  std::mt19937_64 rng(4242);
  for (int iteration = 0; iteration < 3000; ++iteration) {
    LasFile file;
    file.minor = 2 + iteration % 3;
    file.format = file.minor == 4 ? rng() % 11 : rng() % 4;
    file.extra_bytes = rng() % 3;
    file.points = SamplePoints(iteration % 2 == 0);
    std::string bytes = WriteLas(file);
    if (iteration % 2 == 0) {
      // Change a few bytes of the header, where every size lives.
      const size_t header =
          bytes.size() - file.points.size() * (kFormatSize[file.format] + file.extra_bytes);
      for (int k = 1 + rng() % 3; k > 0; --k) {
        bytes[rng() % header] = static_cast<char>(rng());
      }
    } else {
      // Random bytes after the header.
      for (size_t i = bytes.size() - file.points.size() * kFormatSize[file.format];
           i < bytes.size(); ++i) {
        bytes[i] = static_cast<char>(rng());
      }
      bytes.resize(bytes.size() - rng() % 40);
    }
    absl::StatusOr<ReadResult> r = ParseLas(bytes, Limit(1'000'000));
    if (r.ok()) {
      EXPECT_TRUE(r->cloud.Validate().ok());
      continue;
    }
    const absl::StatusCode code = r.status().code();
    EXPECT_TRUE(code == absl::StatusCode::kInvalidArgument || code == absl::StatusCode::kDataLoss ||
                code == absl::StatusCode::kResourceExhausted ||
                code == absl::StatusCode::kUnimplemented)
        << r.status();
  }
}

}  // namespace
}  // namespace primesh::io
