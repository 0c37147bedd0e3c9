// Internal to io: turns rows of named scalar fields into a PointCloud, the same way for every
// format. x/y/z become positions; nx/ny/nz (or normal_x/normal_y/normal_z) normals;
// red/green/blue (or r/g/b, diffuse_red/…) colours, clamped to [0, 255]; every other field a
// scalar attribute of its own name. Rows with a non-finite coordinate are dropped and counted.
#ifndef PRIMESH_IO_CLOUD_BUILDER_H_
#define PRIMESH_IO_CLOUD_BUILDER_H_

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "primesh/io/read.h"

namespace primesh::io::internal {

class CloudBuilder {
 public:
  // `fields`: the names of the values of one row, in row order. `max_points` as ReadOptions.
  CloudBuilder(std::vector<std::string> fields, uint64_t max_points);

  // kInvalidArgument unless the fields include x, y and z.
  absl::Status CheckFields() const;

  // Reserves room for `count` rows; kResourceExhausted when count exceeds max_points. Callers
  // bound `count` by what the file's size can hold before calling, so that a lying header cannot
  // make it allocate.
  absl::Status Reserve(uint64_t count);

  // Adds one row of fields().size() values; kResourceExhausted beyond max_points valid rows.
  // Requires CheckFields() to have passed.
  absl::Status Add(std::span<const double> row);

  const std::vector<std::string>& fields() const { return fields_; }

  // The cloud so far with `format` and `encoding`; attributes lists the fields.
  ReadResult Finish(Format format, std::string encoding) &&;

 private:
  std::vector<std::string> fields_;
  uint64_t max_points_;
  int xyz_[3] = {-1, -1, -1};
  int normal_[3] = {-1, -1, -1};
  int color_[3] = {-1, -1, -1};
  std::vector<int> attribute_fields_;  // field index of each attribute
  ReadResult result_;
};

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_CLOUD_BUILDER_H_
