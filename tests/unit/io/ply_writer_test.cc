// WritePlyVertices and WritePointCloudPly: the exact header, every column type read back
// exactly, whole clouds round-tripped, bad columns rejected, and the file replaced atomically:
// no temporary file left behind, success or failure.
#include "primesh/io/ply_writer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/io/read.h"

namespace primesh::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class PlyWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "ply_writer_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, ignored);
    fs::remove_all(dir_, ignored);
  }

  std::string Path(std::string_view name) const { return (dir_ / name).string(); }

  // The names in the directory, so that a left-over temporary file shows.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  static std::string Contents(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

TEST_F(PlyWriterTest, WritesTheDocumentedHeaderAndALittleEndianBody) {
  const std::vector<float> x = {1.5f, -2};
  const std::vector<uint16_t> id = {0x0102, 0xA0B0};
  ASSERT_TRUE(WritePlyVertices(Path("a.ply"), {{"x", x}, {"id", id}}).ok());
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment primesh\nelement vertex 2\n"
      "property float x\nproperty ushort id\nend_header\n";
  const std::string bytes = Contents(Path("a.ply"));
  ASSERT_EQ(bytes.size(), header.size() + 2 * 6);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  // 1.5f = 0x3FC00000, little endian; then 0x0102 as 02 01.
  EXPECT_EQ(bytes.substr(header.size(), 6), std::string("\x00\x00\xc0\x3f\x02\x01", 6));
  EXPECT_EQ(bytes.substr(header.size() + 10, 2), std::string("\xb0\xa0", 2));
}

TEST_F(PlyWriterTest, EveryColumnTypeReadsBackExactly) {
  const std::vector<float> x = {0, 1, -1}, y = {0.1f, 2, 3}, z = {1e-38f, 3e38f, -0.0f};
  const std::vector<uint8_t> u8 = {0, 255, 7};
  const std::vector<int8_t> i8 = {-128, 127, 0};
  const std::vector<uint16_t> u16 = {0, 65535, 1};
  const std::vector<int16_t> i16 = {-32768, 32767, -1};
  const std::vector<uint32_t> u32 = {0, 4294967295u, 2};
  const std::vector<int32_t> i32 = {std::numeric_limits<int32_t>::min(), 2147483647, -3};
  const std::vector<float> f32 = {0.1f, -3.4e38f, std::numeric_limits<float>::denorm_min()};
  const std::vector<double> f64 = {0.1, -1e300, std::numeric_limits<double>::denorm_min()};
  ASSERT_TRUE(WritePlyVertices(Path("types.ply"), {{"x", x},
                                                   {"y", y},
                                                   {"z", z},
                                                   {"u8", u8},
                                                   {"i8", i8},
                                                   {"u16", u16},
                                                   {"i16", i16},
                                                   {"u32", u32},
                                                   {"i32", i32},
                                                   {"f32", f32},
                                                   {"f64", f64}})
                  .ok());
  absl::StatusOr<ReadResult> r = ReadPointCloud(Path("types.ply"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->encoding, "binary_little_endian");
  ASSERT_EQ(r->cloud.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r->cloud.positions[i], Eigen::Vector3f(x[i], y[i], z[i]));
  }
  auto values = [&](std::string_view name) { return r->cloud.FindAttribute(name)->values; };
  EXPECT_EQ(values("u8"), std::vector<double>(u8.begin(), u8.end()));
  EXPECT_EQ(values("i8"), std::vector<double>(i8.begin(), i8.end()));
  EXPECT_EQ(values("u16"), std::vector<double>(u16.begin(), u16.end()));
  EXPECT_EQ(values("i16"), std::vector<double>(i16.begin(), i16.end()));
  EXPECT_EQ(values("u32"), std::vector<double>(u32.begin(), u32.end()));
  EXPECT_EQ(values("i32"), std::vector<double>(i32.begin(), i32.end()));
  EXPECT_EQ(values("f32"), std::vector<double>(f32.begin(), f32.end()));
  EXPECT_EQ(values("f64"), f64);
  const std::string bytes = Contents(Path("types.ply"));
  for (const char* line : {"property uchar u8\n", "property char i8\n", "property ushort u16\n",
                           "property short i16\n", "property uint u32\n", "property int i32\n",
                           "property float f32\n", "property double f64\n"}) {
    EXPECT_THAT(bytes, HasSubstr(line));
  }
}

TEST_F(PlyWriterTest, PointCloudRoundTripsExactly) {
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}, {-0.1f, 1e-30f, 3e38f}, {0, 0, 0}};
  c.normals = {{0, 0, 1}, {0.6f, 0.8f, 0}, {1, 0, 0}};
  c.colors = {{255, 0, 1}, {2, 3, 4}, {128, 128, 128}};
  c.attributes = {{"intensity", {0.1, 1e300, -5}}, {"segment", {1, 2, 3}}};
  ASSERT_TRUE(WritePointCloudPly(Path("cloud.ply"), c).ok());
  absl::StatusOr<ReadResult> r = ReadPointCloud(Path("cloud.ply"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions, c.positions);
  EXPECT_EQ(r->cloud.normals, c.normals);
  EXPECT_EQ(r->cloud.colors, c.colors);
  ASSERT_EQ(r->cloud.attributes.size(), 2u);
  EXPECT_EQ(r->cloud.attributes[0].name, "intensity");
  EXPECT_EQ(r->cloud.attributes[0].values, c.attributes[0].values);
  EXPECT_EQ(r->cloud.attributes[1].name, "segment");
  EXPECT_EQ(r->cloud.attributes[1].values, c.attributes[1].values);
  EXPECT_THAT(r->attributes, ::testing::ElementsAre("x", "y", "z", "nx", "ny", "nz", "red", "green",
                                                    "blue", "intensity", "segment"));
  const std::string bytes = Contents(Path("cloud.ply"));
  EXPECT_THAT(bytes, HasSubstr("property float nz\nproperty uchar red\n"));
  EXPECT_THAT(bytes, HasSubstr("property double intensity\n"));
}

TEST_F(PlyWriterTest, CloudWithPositionsOnlyHasOnlyXyz) {
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}};
  ASSERT_TRUE(WritePointCloudPly(Path("p.ply"), c).ok());
  const std::string bytes = Contents(Path("p.ply"));
  EXPECT_THAT(bytes, HasSubstr("element vertex 1\nproperty float x\nproperty float y\n"
                               "property float z\nend_header\n"));
  EXPECT_EQ(bytes.size(), bytes.find("end_header\n") + 11 + 12);
}

TEST_F(PlyWriterTest, EmptyCloudRoundTrips) {
  ASSERT_TRUE(WritePointCloudPly(Path("empty.ply"), cloud::PointCloud()).ok());
  absl::StatusOr<ReadResult> r = ReadPointCloud(Path("empty.ply"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->cloud.empty());
}

TEST_F(PlyWriterTest, LargeCloudRoundTripsAcrossChunks) {
  // More than one 4 MiB chunk of rows.
  cloud::PointCloud c;
  const size_t n = 700'000;
  c.positions.resize(n);
  c.attributes = {{"i", std::vector<double>(n)}};
  for (size_t i = 0; i < n; ++i) {
    c.positions[i] = Eigen::Vector3f(float(i), -float(i), 0.5f * float(i));
    c.attributes[0].values[i] = i * 3.0;
  }
  ASSERT_TRUE(WritePointCloudPly(Path("large.ply"), c).ok());
  absl::StatusOr<ReadResult> r = ReadPointCloud(Path("large.ply"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions, c.positions);
  EXPECT_EQ(r->cloud.attributes[0].values, c.attributes[0].values);
}

TEST_F(PlyWriterTest, ColumnsOfDifferentLengthsAreInvalidArgument) {
  const std::vector<float> x = {1, 2}, y = {1};
  absl::Status s = WritePlyVertices(Path("bad.ply"), {{"x", x}, {"y", y}});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("column 'y' has 1 values, column 'x' has 2"));
  EXPECT_THAT(s.message(), HasSubstr(Path("bad.ply")));
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlyWriterTest, BadNamesAreInvalidArgument) {
  const std::vector<float> x = {1};
  for (const std::string& name : std::vector<std::string>{"", "two words", "tab\there", "new\nline",
                                                          std::string("nul\0", 4)}) {
    absl::Status s = WritePlyVertices(Path("bad.ply"), {{name, x}});
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << name;
  }
  absl::Status s = WritePlyVertices(Path("bad.ply"), {{"x", x}, {"x", x}});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("two properties are named 'x'"));
  EXPECT_EQ(WritePlyVertices(Path("bad.ply"), {}).code(), absl::StatusCode::kInvalidArgument);
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}};
  c.attributes = {{"has space", {1}}};
  EXPECT_EQ(WritePointCloudPly(Path("bad.ply"), c).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlyWriterTest, InvalidCloudIsInvalidArgument) {
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}, {4, 5, 6}};
  c.normals = {{0, 0, 1}};
  absl::Status s = WritePointCloudPly(Path("bad.ply"), c);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Listing().empty());
}

TEST_F(PlyWriterTest, MissingDirectoryIsNotFoundNamingThePath) {
  const std::string path = Path("no/such/dir/out.ply");
  const std::vector<float> x = {1};
  absl::Status s = WritePlyVertices(path, {{"x", x}});
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));
}

TEST_F(PlyWriterTest, UnwritableDirectoryIsPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may write anywhere";
  fs::create_directory(dir_ / "locked");
  fs::permissions(dir_ / "locked", fs::perms::owner_read | fs::perms::owner_exec);
  const std::vector<float> x = {1};
  absl::Status s = WritePlyVertices(Path("locked/out.ply"), {{"x", x}});
  EXPECT_EQ(s.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(s.message(), HasSubstr("Permission denied"));
  fs::permissions(dir_ / "locked", fs::perms::owner_all);
}

TEST_F(PlyWriterTest, ReplacesAnExistingFileAndLeavesNoTemporaryFile) {
  std::ofstream(Path("out.ply")) << "old contents";
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}};
  ASSERT_TRUE(WritePointCloudPly(Path("out.ply"), c).ok());
  EXPECT_THAT(Listing(), ::testing::ElementsAre("out.ply"));
  EXPECT_TRUE(Contents(Path("out.ply")).starts_with("ply\n"));
}

TEST_F(PlyWriterTest, FailedRenameLeavesNoTemporaryFileAndTheTargetIntact) {
  // A directory in the way: the temporary file is written, then cannot replace it.
  fs::create_directory(dir_ / "out.ply");
  fs::create_directory(dir_ / "out.ply" / "keep");
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}};
  absl::Status s = WritePointCloudPly(Path("out.ply"), c);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
  EXPECT_THAT(s.message(), HasSubstr(Path("out.ply")));
  EXPECT_THAT(Listing(), ::testing::ElementsAre("out.ply"));
  EXPECT_TRUE(fs::is_directory(dir_ / "out.ply" / "keep"));
}

TEST_F(PlyWriterTest, WritesInTheCurrentDirectoryForABareName) {
  const fs::path previous = fs::current_path();
  fs::current_path(dir_);
  const std::vector<float> x = {1}, y = {2}, z = {3};
  absl::Status s = WritePlyVertices("bare.ply", {{"x", x}, {"y", y}, {"z", z}});
  fs::current_path(previous);
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_THAT(Listing(), ::testing::ElementsAre("bare.ply"));
}

}  // namespace
}  // namespace primesh::io
