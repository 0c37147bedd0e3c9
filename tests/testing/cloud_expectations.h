// GoogleTest expectations on point clouds, shared by the reader tests.
#ifndef PRIMESH_TESTS_TESTING_CLOUD_EXPECTATIONS_H_
#define PRIMESH_TESTS_TESTING_CLOUD_EXPECTATIONS_H_

#include <vector>

#include "gtest/gtest.h"
#include "primesh/cloud/point_cloud.h"

namespace primesh::testing {

// The cloud holds exactly `expected` positions, in order, each equal to its float rounding.
inline void ExpectPositions(const cloud::PointCloud& cloud,
                            const std::vector<std::vector<double>>& expected) {
  ASSERT_EQ(cloud.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(cloud.positions[i][a], static_cast<float>(expected[i][a])) << i << "," << a;
    }
  }
}

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_CLOUD_EXPECTATIONS_H_
