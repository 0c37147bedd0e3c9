// DetectFormat, ParsePointCloud and ReadPointCloud: the format told by magic bytes then by
// extension, dispatch to the right parser, and errors that name the file.
#include "primesh/io/read.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/io/ply_writer.h"

namespace primesh::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kPly =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n1 2 3\n4 5 6\n";

TEST(DetectFormatTest, MagicBytesWinOverTheExtension) {
  EXPECT_EQ(*DetectFormat(kPly, "scan.xyz"), Format::kPly);
  EXPECT_EQ(*DetectFormat("ply\r\nformat ascii 1.0\r\n", "scan"), Format::kPly);
  EXPECT_EQ(*DetectFormat("LASF\x01\x02", "scan.txt"), Format::kLas);
  EXPECT_EQ(*DetectFormat("LASF\x01\x02", "scan.LAZ"), Format::kLaz);
  EXPECT_EQ(*DetectFormat("# .PCD v0.7\n", "scan.ply.bak"), Format::kPcd);
  EXPECT_EQ(*DetectFormat("VERSION 0.7\n", "scan"), Format::kPcd);
}

TEST(DetectFormatTest, TextIsToldByTheExtensionInAnyCase) {
  EXPECT_EQ(*DetectFormat("1 2 3\n", "a.xyz"), Format::kXyz);
  EXPECT_EQ(*DetectFormat("1 2 3\n", "a.TXT"), Format::kXyz);
  EXPECT_EQ(*DetectFormat("1 2 3\n", "dir.v2/a.asc"), Format::kXyz);
  EXPECT_EQ(*DetectFormat("3\n1 2 3\n", "a.Pts"), Format::kPts);
  EXPECT_EQ(*DetectFormat("x,y,z\n", "a.csv"), Format::kCsv);
}

TEST(DetectFormatTest, BinaryExtensionWithoutItsMagicIsInvalidArgument) {
  for (const char* name : {"a.ply", "a.las", "a.laz"}) {
    absl::StatusOr<Format> f = DetectFormat("1 2 3\n", name);
    EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument) << name;
    EXPECT_THAT(f.status().message(), HasSubstr("byte 0: expected")) << name;
  }
}

// A PCD header may open with any of its lines, so a .pcd goes to the PCD parser, which names the
// fault precisely.
TEST(DetectFormatTest, PcdExtensionGoesToThePcdParser) {
  EXPECT_EQ(*DetectFormat("FIELDS x y z\n", "a.pcd"), Format::kPcd);
  absl::StatusOr<ReadResult> r = ParsePointCloud("1 2 3\n", "a.pcd");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("a.pcd"));
}

TEST(DetectFormatTest, UnknownFormatIsInvalidArgument) {
  for (const char* name : {"a.obj", "noextension", ""}) {
    absl::StatusOr<Format> f = DetectFormat("1 2 3\n", name);
    EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument) << name;
    EXPECT_THAT(f.status().message(), HasSubstr("unknown point-cloud format"));
  }
}

TEST(FormatNameTest, NamesEveryFormat) {
  EXPECT_EQ(FormatName(Format::kPly), "ply");
  EXPECT_EQ(FormatName(Format::kXyz), "xyz");
  EXPECT_EQ(FormatName(Format::kPts), "pts");
  EXPECT_EQ(FormatName(Format::kCsv), "csv");
  EXPECT_EQ(FormatName(Format::kPcd), "pcd");
  EXPECT_EQ(FormatName(Format::kLas), "las");
  EXPECT_EQ(FormatName(Format::kLaz), "laz");
}

TEST(ParsePointCloudTest, DispatchesOnTheDetectedFormat) {
  absl::StatusOr<ReadResult> r = ParsePointCloud(kPly, "a.ply");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kPly);
  EXPECT_EQ(r->encoding, "ascii");
  EXPECT_EQ(r->cloud.size(), 2u);

  for (auto [name, format] : {std::pair{"a.xyz", Format::kXyz}, std::pair{"a.pts", Format::kPts},
                              std::pair{"a.csv", Format::kCsv}}) {
    r = ParsePointCloud("1,2,3\n4,5,6\n7,8,9\n", name);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->format, format) << name;
    EXPECT_EQ(r->encoding, "text");
    EXPECT_EQ(r->cloud.size(), 3u);
  }
}

TEST(ParsePointCloudTest, TheFormatOptionOverridesDetection) {
  ReadOptions options;
  options.format = Format::kCsv;
  absl::StatusOr<ReadResult> r = ParsePointCloud("1 2 3\n", "points.dat", options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kCsv);
}

TEST(ParsePointCloudTest, ErrorsArePrefixedWithTheName) {
  absl::StatusOr<ReadResult> r = ParsePointCloud("1 2 3\n4 5\n", "dir/scan.xyz");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("dir/scan.xyz: line 2: expected 3 numbers"));

  r = ParsePointCloud("", "empty.ply");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("empty.ply: byte 0: expected the PLY magic"));

  r = ParsePointCloud("", "empty.xyz");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("empty.xyz: the file is empty"));
}

TEST(ParsePointCloudTest, LazIsUnimplemented) {
  absl::StatusOr<ReadResult> r = ParsePointCloud("LASF....", "scan.laz");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnimplemented);
  EXPECT_THAT(r.status().message(), HasSubstr("scan.laz: LAZ"));
}

class ReadPointCloudTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "read_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(std::string_view name, std::string_view bytes) {
    std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  fs::path dir_;
};

TEST_F(ReadPointCloudTest, ReadsAFile) {
  absl::StatusOr<ReadResult> r = ReadPointCloud(Write("scan.ply", kPly));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions[1], Eigen::Vector3f(4, 5, 6));

  r = ReadPointCloud(Write("scan.pts", "2\n1 2 3 4 5 6 7\n1 2 3 4 5 6 7\n"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->format, Format::kPts);
}

TEST_F(ReadPointCloudTest, ReadsWhatTheWriterWrote) {
  cloud::PointCloud c;
  c.positions = {{1, 2, 3}, {4, 5, 6}};
  c.colors = {{1, 2, 3}, {4, 5, 6}};
  const std::string path = (dir_ / "copy.ply").string();
  ASSERT_TRUE(WritePointCloudPly(path, c).ok());
  absl::StatusOr<ReadResult> r = ReadPointCloud(path);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.positions, c.positions);
  EXPECT_EQ(r->cloud.colors, c.colors);
}

TEST_F(ReadPointCloudTest, MissingFileIsNotFoundNamingTheFile) {
  const std::string path = (dir_ / "missing.ply").string();
  absl::StatusOr<ReadResult> r = ReadPointCloud(path);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(r.status().message(), HasSubstr(path));
  EXPECT_THAT(r.status().message(), HasSubstr("No such file or directory"));
}

TEST_F(ReadPointCloudTest, DirectoryIsInvalidArgument) {
  absl::StatusOr<ReadResult> r = ReadPointCloud(dir_.string());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("not a regular file"));
}

TEST_F(ReadPointCloudTest, EmptyFileIsInvalidArgument) {
  for (const char* name : {"empty.ply", "empty.xyz", "empty.csv", "empty.pts"}) {
    absl::StatusOr<ReadResult> r = ReadPointCloud(Write(name, ""));
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << name << r.status();
    EXPECT_THAT(r.status().message(), HasSubstr(name));
  }
}

TEST_F(ReadPointCloudTest, TruncatedFileIsDataLossNamingTheFile) {
  std::string ply = kPly;
  ply.replace(ply.find("vertex 2"), 8, "vertex 3");
  const std::string path = Write("short.ply", ply);
  absl::StatusOr<ReadResult> r = ReadPointCloud(path);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr(path + ": line 9: the body ends after 2 of 3"));
}

}  // namespace
}  // namespace primesh::io
