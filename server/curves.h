// The optimised boundary curves (paper §2.4) as the API's flat Curves message, which
// GetJobResult returns inline. A finished job keeps it beside its artifacts in kCurvesFile.
#ifndef PRIMESH_SERVER_CURVES_H_
#define PRIMESH_SERVER_CURVES_H_

#include <string_view>

#include "primesh/optimize/optimize.h"
#include "primesh/v1/resources.pb.h"

namespace primesh::server {

// Internal to the server (not an ArtifactKind): the serialized v1::Curves of a job.
inline constexpr std::string_view kCurvesFile = "curves.binpb";

v1::Curves ToCurvesMessage(const optimize::OptimizedCurves& curves);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_CURVES_H_
