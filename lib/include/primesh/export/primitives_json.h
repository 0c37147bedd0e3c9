// primitives.json of `primesh detect`: {"primitives": [ … ]}, one object per shape with `id`,
// `type`, `point_count`, `rms` and its parameters in input units —
//   plane `normal` (unit), `d` (normal·x + d = 0); sphere `center`, `radius`; cylinder
//   `axis_point`, `axis` (unit), `radius`; cone `apex`, `axis` (unit, into the cone),
//   `half_angle` (radians); torus `center`, `axis` (unit), `major_radius`, `minor_radius`.
//
//   PRIMESH_RETURN_IF_ERROR(WritePrimitivesJson("out/primitives.json", detection.primitives));
#ifndef PRIMESH_EXPORT_PRIMITIVES_JSON_H_
#define PRIMESH_EXPORT_PRIMITIVES_JSON_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "primesh/detect/efficient_ransac.h"

namespace primesh::exporter {

// The JSON text, pretty-printed.
std::string PrimitivesJson(const std::vector<detect::Primitive>& primitives);

// Writes PrimitivesJson to `path` (a temporary file renamed into place).
absl::Status WritePrimitivesJson(const std::string& path,
                                 const std::vector<detect::Primitive>& primitives);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_PRIMITIVES_JSON_H_
