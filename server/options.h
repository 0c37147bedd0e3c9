// ReconstructionOptions (the API message) to the library's pipeline::ReconstructOptions: unset
// fields keep the library's defaults; a bad value is kInvalidArgument naming the field.
#ifndef PRIMESH_SERVER_OPTIONS_H_
#define PRIMESH_SERVER_OPTIONS_H_

#include "absl/status/statusor.h"
#include "primesh/pipeline/reconstruct.h"
#include "primesh/v1/resources.pb.h"

namespace primesh::server {

absl::StatusOr<pipeline::ReconstructOptions> ToLibraryOptions(const v1::ReconstructionOptions& in);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_OPTIONS_H_
