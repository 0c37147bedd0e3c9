#include "primesh/io/write_file.h"

#include "atomic_file.h"
#include "primesh/core/status_macros.h"

namespace primesh::io {

absl::Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  PRIMESH_ASSIGN_OR_RETURN(internal::AtomicFile file, internal::AtomicFile::Create(path));
  PRIMESH_RETURN_IF_ERROR(file.Append(bytes));
  return file.Commit();
}

}  // namespace primesh::io
