# Tests of lib/detect.
primesh_test(NAME plane_test SRCS plane_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME efficient_ransac_test SRCS efficient_ransac_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME sphere_test SRCS sphere_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME cylinder_test SRCS cylinder_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME cone_test SRCS cone_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME least_squares_test SRCS least_squares_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME bitmap_test SRCS bitmap_test.cc DEPS primesh::detect primesh::testing)
# The internal headers under test.
target_include_directories(bitmap_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src/detect)
primesh_test(NAME torus_test SRCS torus_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME signed_distance_test SRCS signed_distance_test.cc DEPS primesh::detect primesh::testing)
primesh_test(NAME scan_scenes_test SRCS scan_scenes_test.cc DEPS primesh::detect primesh::estimate primesh::testing)
primesh_test(NAME claim_outliers_test SRCS claim_outliers_test.cc DEPS primesh::detect)
