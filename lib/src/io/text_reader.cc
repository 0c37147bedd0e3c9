#include "primesh/io/read.h"

namespace primesh::io {

// Placeholder until the reader lands (being written in this session).
absl::StatusOr<ReadResult> ParseText(std::string_view, Format, const ReadOptions&) {
  return absl::UnimplementedError("ParseText: not yet written");
}

}  // namespace primesh::io
