// Internal to export: what a Draco encoder wrote, as our bytes or our status.
#ifndef PRIMESH_EXPORT_DRACO_BYTES_H_
#define PRIMESH_EXPORT_DRACO_BYTES_H_

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "draco/core/encoder_buffer.h"
#include "draco/core/status.h"
#include "primesh/core/absl_compat.h"

namespace primesh::exporter::internal {

// The bytes in `buffer` when `status` is ok, else kInternal naming the encoder `what`.
inline absl::StatusOr<std::string> DracoBytes(const draco::Status& status,
                                              const draco::EncoderBuffer& buffer,
                                              std::string_view what) {
  if (!status.ok()) {
    return absl::InternalError(absl::StrCat(Absl(what), ": ", status.error_msg_string()));
  }
  return std::string(buffer.data(), buffer.size());
}

}  // namespace primesh::exporter::internal

#endif  // PRIMESH_EXPORT_DRACO_BYTES_H_
