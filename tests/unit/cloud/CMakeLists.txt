# Tests of lib/cloud, one binary per source file.
primesh_test(NAME point_cloud_test SRCS point_cloud_test.cc DEPS primesh::cloud)
primesh_test(NAME kd_tree_test SRCS kd_tree_test.cc DEPS primesh::cloud primesh::testing)
