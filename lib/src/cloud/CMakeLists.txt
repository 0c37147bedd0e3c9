primesh_library(NAME cloud
  SRCS kd_tree.cc point_cloud.cc spatial_order.cc tree_pyramid.cc
  DEPS primesh::core Eigen3::Eigen nanoflann::nanoflann absl::strings)
