// The one place where absl::Status becomes grpc::Status: the same canonical code and message,
// and the status's payloads (e.g. primesh.v1.UploadOffsetMismatch) packed as google.rpc.Status
// details in the `grpc-status-details-bin` trailer.
#ifndef PRIMESH_SERVER_STATUS_H_
#define PRIMESH_SERVER_STATUS_H_

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace primesh::server {

grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_STATUS_H_
