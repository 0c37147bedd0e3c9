#include "primesh/cloud/point_cloud.h"

#include <array>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace primesh::cloud {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

using Rgb = std::array<uint8_t, 3>;

// Four points with every per-point array filled; point i has x = i.
PointCloud FullCloud() {
  PointCloud cloud;
  cloud.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  cloud.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, 0, -1}};
  cloud.colors = {Rgb{10, 0, 0}, Rgb{11, 0, 0}, Rgb{12, 0, 0}, Rgb{13, 0, 0}};
  cloud.attributes.push_back({"intensity", {0.0, 0.1, 0.2, 0.3}});
  cloud.attributes.push_back({"gps_time", {100, 101, 102, 103}});
  return cloud;
}

TEST(PointCloudTest, SizeAndOptionalArrays) {
  PointCloud empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_FALSE(empty.has_normals());
  EXPECT_FALSE(empty.has_colors());
  const PointCloud full = FullCloud();
  EXPECT_FALSE(full.empty());
  EXPECT_EQ(full.size(), 4u);
  EXPECT_TRUE(full.has_normals());
  EXPECT_TRUE(full.has_colors());
}

TEST(PointCloudTest, ValidateAcceptsConsistentClouds) {
  EXPECT_TRUE(PointCloud().Validate().ok());
  EXPECT_TRUE(FullCloud().Validate().ok());
  PointCloud positions_only = FullCloud();
  positions_only.normals.clear();
  positions_only.colors.clear();
  positions_only.attributes.clear();
  EXPECT_TRUE(positions_only.Validate().ok());
  PointCloud empty_with_attribute;
  empty_with_attribute.attributes.push_back({"intensity", {}});
  EXPECT_TRUE(empty_with_attribute.Validate().ok());
}

TEST(PointCloudTest, ValidateNamesMismatchedNormals) {
  PointCloud cloud = FullCloud();
  cloud.normals.pop_back();
  const absl::Status status = cloud.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("normals"));
  EXPECT_THAT(std::string(status.message()), Not(HasSubstr("colors")));
}

TEST(PointCloudTest, ValidateNamesMismatchedColors) {
  PointCloud cloud = FullCloud();
  cloud.colors.push_back(Rgb{1, 2, 3});
  const absl::Status status = cloud.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("colors"));
  EXPECT_THAT(std::string(status.message()), Not(HasSubstr("normals")));
}

TEST(PointCloudTest, ValidateNamesMismatchedAttribute) {
  PointCloud cloud = FullCloud();
  cloud.attributes[1].values.pop_back();
  const absl::Status status = cloud.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("gps_time"));
  EXPECT_THAT(std::string(status.message()), Not(HasSubstr("intensity")));
}

TEST(PointCloudTest, ValidateRejectsAnEmptyAttributeOfANonEmptyCloud) {
  // Unlike normals and colours, an attribute has no "absent" form: it holds a value per point.
  PointCloud cloud = FullCloud();
  cloud.attributes.push_back({"segment", {}});
  const absl::Status status = cloud.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("segment"));
}

TEST(PointCloudTest, FilterKeepsOrderInEveryArray) {
  PointCloud cloud = FullCloud();
  cloud.viewpoint = Viewpoint{.origin = {1, 2, 3}};
  cloud.Filter({true, false, true, true});
  ASSERT_TRUE(cloud.Validate().ok());
  EXPECT_THAT(cloud.positions, ElementsAre(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(2, 0, 0),
                                           Eigen::Vector3f(3, 0, 0)));
  EXPECT_THAT(cloud.normals, ElementsAre(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0),
                                         Eigen::Vector3f(0, 0, -1)));
  EXPECT_THAT(cloud.colors, ElementsAre(Rgb{10, 0, 0}, Rgb{12, 0, 0}, Rgb{13, 0, 0}));
  EXPECT_THAT(cloud.attributes[0].values, ElementsAre(0.0, 0.2, 0.3));
  EXPECT_THAT(cloud.attributes[1].values, ElementsAre(100, 102, 103));
  EXPECT_EQ(cloud.attributes[0].name, "intensity");
  ASSERT_TRUE(cloud.viewpoint.has_value());
  EXPECT_EQ(cloud.viewpoint->origin, Eigen::Vector3d(1, 2, 3));
}

TEST(PointCloudTest, FilterLeavesAbsentArraysAbsent) {
  PointCloud cloud;
  cloud.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  cloud.Filter({false, true, false});
  EXPECT_THAT(cloud.positions, ElementsAre(Eigen::Vector3f(1, 1, 1)));
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_FALSE(cloud.has_colors());
}

TEST(PointCloudTest, FilterCanKeepEverythingOrNothing) {
  PointCloud all = FullCloud();
  all.Filter({true, true, true, true});
  EXPECT_EQ(all.size(), 4u);
  EXPECT_EQ(all.positions, FullCloud().positions);
  PointCloud none = FullCloud();
  none.Filter({false, false, false, false});
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(none.normals.empty());
  EXPECT_TRUE(none.colors.empty());
  EXPECT_TRUE(none.attributes[0].values.empty());
  EXPECT_TRUE(none.Validate().ok());
}

TEST(PointCloudTest, BoundingBoxSpansThePositions) {
  PointCloud cloud;
  cloud.positions = {{1, -2, 3}, {-4, 5, 0.5f}, {2, 0, -6}};
  const Eigen::AlignedBox3f box = cloud.BoundingBox();
  EXPECT_EQ(box.min(), Eigen::Vector3f(-4, -2, -6));
  EXPECT_EQ(box.max(), Eigen::Vector3f(2, 5, 3));
}

TEST(PointCloudTest, BoundingBoxOfOnePointIsThatPoint) {
  PointCloud cloud;
  cloud.positions = {{1, 2, 3}};
  const Eigen::AlignedBox3f box = cloud.BoundingBox();
  EXPECT_FALSE(box.isEmpty());
  EXPECT_EQ(box.min(), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(box.max(), Eigen::Vector3f(1, 2, 3));
}

TEST(PointCloudTest, BoundingBoxOfAnEmptyCloudIsEmpty) {
  EXPECT_TRUE(PointCloud().BoundingBox().isEmpty());
}

TEST(PointCloudTest, FindAttribute) {
  const PointCloud cloud = FullCloud();
  EXPECT_EQ(cloud.FindAttribute("intensity"), &cloud.attributes[0]);
  EXPECT_EQ(cloud.FindAttribute("gps_time"), &cloud.attributes[1]);
  EXPECT_EQ(cloud.FindAttribute("missing"), nullptr);
  EXPECT_EQ(cloud.FindAttribute(""), nullptr);
  EXPECT_EQ(cloud.FindAttribute("Intensity"), nullptr);  // names are case-sensitive
  const std::string padded = "gps_time_extra";
  EXPECT_EQ(cloud.FindAttribute(std::string_view(padded).substr(0, 8)), &cloud.attributes[1]);
}

}  // namespace
}  // namespace primesh::cloud
