// ParseText: XYZ / PTS / CSV rows with any separator, header or none; the column rule for
// headerless files; PTS counts; every kind of bad row rejected with its line and column.
#include <cmath>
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

using ::testing::ElementsAre;
using ::testing::HasSubstr;

absl::StatusOr<ReadResult> Parse(std::string_view text, Format format = Format::kXyz) {
  return ParseText(text, format, {});
}

ReadOptions Limit(uint64_t max_points) {
  ReadOptions options;
  options.max_points = max_points;
  return options;
}

std::vector<double> Values(const ReadResult& r, std::string_view name) {
  const cloud::ScalarAttribute* a = r.cloud.FindAttribute(name);
  return a == nullptr ? std::vector<double>{-12345} : a->values;
}

TEST(TextReaderTest, ReadsThreeColumnsAsPositionsExactly) {
  absl::StatusOr<ReadResult> r = Parse("0.1 0.2 0.3\n-1e-7 12345.678 +5\n3e38 -3e38 1e-38\n");
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{0.1, 0.2, 0.3}, {-1e-7, 12345.678, 5}, {3e38, -3e38, 1e-38}});
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z"));
  EXPECT_EQ(r->format, Format::kXyz);
  EXPECT_EQ(r->encoding, "text");
  EXPECT_EQ(r->dropped, 0u);
  EXPECT_TRUE(r->cloud.Validate().ok());
}

TEST(TextReaderTest, AcceptsWhiteSpaceCommasAndSemicolons) {
  for (std::string_view text :
       {"1 2 3\n4 5 6\n", "1\t2\t3\n4\t 5   6", "1,2,3\n4,5,6\n", "1, 2 ,3\r\n4 ,5, 6\r\n",
        "1;2;3\n4; 5; 6\n", "  1 2 3  \n\n\n4 5 6\n\n", "1,2,3,\n4,5,6,\n"}) {
    absl::StatusOr<ReadResult> r = Parse(text, Format::kCsv);
    ASSERT_TRUE(r.ok()) << text << r.status();
    ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
    EXPECT_EQ(r->format, Format::kCsv);
  }
}

TEST(TextReaderTest, SemicolonFilesDoNotSplitAtCommas) {
  // "1,5" is a decimal comma, which is not supported: better an error than six wrong columns.
  absl::StatusOr<ReadResult> r = Parse("x;y;z\n1,5;2,5;3,5\n", Format::kCsv);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 2, column 1: '1,5' is not a number"));
}

TEST(TextReaderTest, SkipsBlankAndCommentLines) {
  absl::StatusOr<ReadResult> r =
      Parse("# scan of the lab\n\n// exported\n1 2 3\n   # indented comment\n\n4 5 6\n//\n");
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}});
}

TEST(TextReaderTest, FourColumnsAreIntensity) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 0.5\n4 5 6 -7\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "intensity"));
  EXPECT_EQ(Values(*r, "intensity"), (std::vector<double>{0.5, -7}));
}

TEST(TextReaderTest, SixColumnsOfUnitVectorsAreNormals) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 0 0 1\n4 5 6 0.577 0.577 0.577\n7 8 9 0 0 0\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "nx", "ny", "nz"));
  ASSERT_TRUE(r->cloud.has_normals());
  EXPECT_FALSE(r->cloud.has_colors());
  EXPECT_EQ(r->cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_NEAR(r->cloud.normals[1].norm(), 1.0f, 1e-6);
}

TEST(TextReaderTest, SixColumnsOfBytesAreColors) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 255 0 10\n4 5 6 0 0 1\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "red", "green", "blue"));
  ASSERT_TRUE(r->cloud.has_colors());
  EXPECT_FALSE(r->cloud.has_normals());
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{255, 0, 10}));
  EXPECT_EQ(r->cloud.colors[1], (std::array<uint8_t, 3>{0, 0, 1}));
}

TEST(TextReaderTest, SixColumnsOfNeitherAreKeptAsAttributes) {
  // Colours as fractions would be rounded to 0 or 1; keep them exactly instead.
  absl::StatusOr<ReadResult> r = Parse("1 2 3 0.5 0.25 0.125\n4 5 6 300 2 1\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "column4", "column5", "column6"));
  EXPECT_EQ(Values(*r, "column4"), (std::vector<double>{0.5, 300}));
  EXPECT_FALSE(r->cloud.has_colors());
  EXPECT_FALSE(r->cloud.has_normals());
}

TEST(TextReaderTest, SevenColumnsAreThePtsConvention) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 -1024 255 128 0\n4 5 6 17 1 2 3\n", Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "intensity", "red", "green", "blue"));
  EXPECT_EQ(Values(*r, "intensity"), (std::vector<double>{-1024, 17}));
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{255, 128, 0}));
  EXPECT_EQ(r->format, Format::kPts);

  r = Parse("1 2 3 -1024 0.5 0.5 0.5\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes,
              ElementsAre("x", "y", "z", "intensity", "column5", "column6", "column7"));
}

TEST(TextReaderTest, NineColumnsAreColorsAndNormalsInEitherOrder) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 10 20 30 0 1 0\n4 5 6 0 0 1 1 0 0\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "red", "green", "blue", "nx", "ny", "nz"));
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{10, 20, 30}));
  EXPECT_EQ(r->cloud.normals[0], Eigen::Vector3f(0, 1, 0));

  r = Parse("1 2 3 0 0.6 0.8 10 20 30\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"));
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{10, 20, 30}));

  r = Parse("1 2 3 0.5 0.6 0.8 10 20 30.5\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->attributes[3], "column4");
  EXPECT_EQ(r->attributes[8], "column9");
}

TEST(TextReaderTest, OtherColumnCountsKeepTheirPosition) {
  absl::StatusOr<ReadResult> r = Parse("1 2 3 4 5\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "column4", "column5"));
  EXPECT_EQ(Values(*r, "column5"), std::vector<double>{5});
}

TEST(TextReaderTest, HeaderNamesTheColumns) {
  absl::StatusOr<ReadResult> r = Parse("x,y,z,nx,ny,nz,r,g,b\n1,2,3,0,0,2,255,0,7\n", Format::kCsv);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "nx", "ny", "nz", "r", "g", "b"));
  EXPECT_EQ(r->cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{255, 0, 7}));

  r = Parse("X Y Z Intensity\n1 2 3 0.5\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("X", "Y", "Z", "Intensity"));
  EXPECT_EQ(Values(*r, "Intensity"), std::vector<double>{0.5});

  // Any order, quoted names, and names that no rule knows.
  r = Parse("\"time\";\"Z\";\"Y\";\"X\"\n100;3;2;1\n", Format::kCsv);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}});
  EXPECT_EQ(Values(*r, "time"), std::vector<double>{100});
}

TEST(TextReaderTest, CommentHeaderNamesTheColumnsWhenItFits) {
  // CloudCompare writes its header as a comment.
  absl::StatusOr<ReadResult> r = Parse("//X,Y,Z,R,G,B\n1,2,3,0.5,0.5,0.5\n", Format::kCsv);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("X", "Y", "Z", "R", "G", "B"));
  ASSERT_TRUE(r->cloud.has_colors());  // named colours, rounded as the names say
  EXPECT_EQ(r->cloud.colors[0], (std::array<uint8_t, 3>{1, 1, 1}));

  // A comment that does not fit the rows is only a comment.
  r = Parse("# x y z intensity\n1 2 3\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z"));
}

TEST(TextReaderTest, HeaderThatNamesNoAxesIsIgnored) {
  absl::StatusOr<ReadResult> r = Parse("Scan 4 exported 2021-03-02\n1 2 3 0 0 1\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "nx", "ny", "nz"));
  ExpectPositions(r->cloud, {{1, 2, 3}});
}

TEST(TextReaderTest, HeaderWithOtherColumnsThanTheRowsIsDataLoss) {
  absl::StatusOr<ReadResult> r = Parse("x y z intensity\n1 2 3\n");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(),
              HasSubstr("line 2: expected 4 numbers (the columns of line 1), found 3"));
}

TEST(TextReaderTest, HeaderWithoutRowsIsAnEmptyCloud) {
  absl::StatusOr<ReadResult> r = Parse("x,y,z,intensity\n", Format::kCsv);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->cloud.empty());
  EXPECT_THAT(r->attributes, ElementsAre("x", "y", "z", "intensity"));
}

TEST(TextReaderTest, PtsCountIsChecked) {
  absl::StatusOr<ReadResult> r = Parse("2\n1 2 3 4 5 6 7\n8 9 10 11 12 13 14\n", Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {8, 9, 10}});

  r = Parse("3\n1 2 3 4 5 6 7\n8 9 10 11 12 13 14\n", Format::kPts);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 1: header says 3 points, body has 2"));

  r = Parse("1\n1 2 3\n4 5 6\n", Format::kPts);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("header says 1 points, body has 2"));
}

TEST(TextReaderTest, PtsCountCountsRowsDroppedForNaN) {
  absl::StatusOr<ReadResult> r = Parse("2\nnan 2 3\n4 5 6\n", Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->cloud.size(), 1u);
  EXPECT_EQ(r->dropped, 1u);
}

TEST(TextReaderTest, PtsBlocksOfConcatenatedScansAreEachChecked) {
  const std::string two_scans = "2\n1 2 3\n4 5 6\n1\n7 8 9\n";
  absl::StatusOr<ReadResult> r = Parse(two_scans, Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}});

  r = Parse("2\n1 2 3\n1\n4 5 6\n7 8 9\n", Format::kPts);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 1: header says 2 points, body has 1"));
}

TEST(TextReaderTest, PtsCountBeforeAHeader) {
  absl::StatusOr<ReadResult> r = Parse("1\nX Y Z Intensity\n1 2 3 4\n", Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(r->attributes, ElementsAre("X", "Y", "Z", "Intensity"));
}

TEST(TextReaderTest, EmptyPtsIsAnEmptyCloud) {
  absl::StatusOr<ReadResult> r = Parse("0\n", Format::kPts);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->cloud.empty());
}

TEST(TextReaderTest, PtsCountBeyondTheLimitFailsBeforeTheRows) {
  absl::StatusOr<ReadResult> r = ParseText("1000\n1 2 3\n", Format::kPts, Limit(999));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted) << r.status();
}

TEST(TextReaderTest, HugePtsCountAllocatesNothing) {
  absl::StatusOr<ReadResult> r =
      ParseText("1000000000000000000\n1 2 3\n", Format::kPts, Limit(uint64_t{1} << 62));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << r.status();
}

TEST(TextReaderTest, MaxPointsLimitsTheValidRows) {
  EXPECT_TRUE(ParseText("1 2 3\n4 5 6\n", Format::kXyz, Limit(2)).ok());
  absl::StatusOr<ReadResult> r = ParseText("1 2 3\n4 5 6\n7 8 9\n", Format::kXyz, Limit(2));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted) << r.status();
  EXPECT_TRUE(ParseText("1 2 3\nnan 0 0\n4 5 6\n", Format::kXyz, Limit(2)).ok());
}

TEST(TextReaderTest, DropsAndCountsNonFinitePoints) {
  absl::StatusOr<ReadResult> r = Parse(
      "1 2 3 10\nnan 0 0 11\n0 inf 0 12\n0 0 -INF 13\n0 1e400 0 14\nNaN 0 0 15\n4 5 6 16\n"
      "1e-400 0 -1e-400 17\n");
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectPositions(r->cloud, {{1, 2, 3}, {4, 5, 6}, {0, 0, 0}});
  EXPECT_EQ(r->dropped, 5u);
  EXPECT_EQ(Values(*r, "intensity"), (std::vector<double>{10, 16, 17}));
  EXPECT_TRUE(std::signbit(r->cloud.positions[2].z()));
}

TEST(TextReaderTest, ReadsDegenerateClouds) {
  const std::vector<std::vector<std::vector<double>>> clouds = {
      {{0.5, 0.5, 0.5}},
      {{2, 2, 2}, {2, 2, 2}, {2, 2, 2}},
      {{0, 0, 0}, {1, 2, 3}, {2, 4, 6}, {-1, -2, -3}},
  };
  for (const auto& rows : clouds) {
    std::string text;
    for (const auto& row : rows) absl::StrAppend(&text, row[0], " ", row[1], " ", row[2], "\n");
    absl::StatusOr<ReadResult> r = Parse(text);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectPositions(r->cloud, rows);
  }
}

TEST(TextReaderTest, RowWithTheWrongNumberOfColumnsIsDataLoss) {
  std::string text;
  for (int i = 1; i <= 16; ++i) absl::StrAppend(&text, i, " 0 0 0 1 0\n");
  absl::StatusOr<ReadResult> r = Parse(text + "1 2 3 4\n");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 17: expected 6 numbers, found 4"));

  r = Parse(text + "1 2 3 4 5 6 7 8\n");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 17: expected 6 numbers, found 8"));

  r = Parse("1,2,3\n4,,6\n", Format::kCsv);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("line 2, column 2: '' is not a number"));
}

TEST(TextReaderTest, ValueThatIsNotANumberIsDataLoss) {
  std::string text;
  for (int i = 1; i <= 16; ++i) absl::StrAppend(&text, i, " 0 0\n");
  for (std::string_view bad : {"abc", "1.2.3", "0x10", "--1", "+-1", "1e", "1,5"}) {
    absl::StatusOr<ReadResult> r = Parse(text + "1 2 " + std::string(bad) + "\n");
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss) << bad;
    if (bad == "1,5") continue;  // two fields
    EXPECT_THAT(r.status().message(),
                HasSubstr("line 17, column 3: '" + std::string(bad) + "' is not a number"));
  }
}

TEST(TextReaderTest, BinaryJunkInMessagesIsEscapedAndCut) {
  const std::string junk = "1 2 \x01\x02" + std::string(100, 'z') + "\n";
  absl::StatusOr<ReadResult> r = Parse("1 2 3\n" + junk);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(r.status().message(), HasSubstr("column 3: '\\x01\\x02zzz"));
  EXPECT_LT(r.status().message().size(), 120u);
}

TEST(TextReaderTest, FileWithoutPointsIsInvalidArgument) {
  for (std::string_view text : {"", "\n\n  \n", "# only\n// comments\n", "Title line only\n"}) {
    absl::StatusOr<ReadResult> r = Parse(text);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << "'" << text << "'";
  }
  EXPECT_THAT(Parse("").status().message(), HasSubstr("the file is empty"));
}

TEST(TextReaderTest, RowsOfFewerThanThreeNumbersAreInvalidArgument) {
  absl::StatusOr<ReadResult> r = Parse("# c\n1 2\n3 4\n");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(),
              HasSubstr("line 2: expected at least 3 numbers (x y z), found 2"));
}

TEST(TextReaderTest, RejectsFormatsThatAreNotText) {
  EXPECT_EQ(ParseText("1 2 3\n", Format::kPly, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(TextReaderTest, SurvivesRandomInput) {
  std::mt19937_64 rng(99);
  static constexpr char kText[] = "0123456789 .,;-+eE\nnaif#/\r\txyz";
  for (int iteration = 0; iteration < 2000; ++iteration) {
    std::string text = iteration % 3 == 0 ? "x y z\n" : iteration % 3 == 1 ? "5\n" : "";
    const size_t length = rng() % 300;
    const bool binary = rng() % 4 == 0;
    for (size_t i = 0; i < length; ++i) {
      text += binary ? static_cast<char>(rng()) : kText[rng() % (sizeof(kText) - 1)];
    }
    absl::StatusOr<ReadResult> r = ParseText(text, Format::kXyz, Limit(1000));
    if (r.ok()) {
      EXPECT_TRUE(r->cloud.Validate().ok());
    } else {
      EXPECT_THAT(r.status().code(),
                  ::testing::AnyOf(absl::StatusCode::kInvalidArgument, absl::StatusCode::kDataLoss))
          << r.status();
    }
  }
}

}  // namespace
}  // namespace primesh::io
