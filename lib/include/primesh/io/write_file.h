// Writing a whole file so that readers see it complete or not at all: the bytes go to a
// temporary file beside `path`, are flushed to disk and renamed over it.
//
//   PRIMESH_RETURN_IF_ERROR(io::WriteFileAtomically("out/primitives.json", text));
#ifndef PRIMESH_IO_WRITE_FILE_H_
#define PRIMESH_IO_WRITE_FILE_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace primesh::io {

// Errors carry the path and the system's reason: kNotFound for a missing directory,
// kPermissionDenied, kResourceExhausted for a full disk, kUnavailable otherwise.
absl::Status WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace primesh::io

#endif  // PRIMESH_IO_WRITE_FILE_H_
