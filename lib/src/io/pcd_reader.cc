#include "primesh/io/read.h"

namespace primesh::io {

// Placeholder until the reader lands (being written in this session).
absl::StatusOr<ReadResult> ParsePcd(std::string_view, const ReadOptions&) {
  return absl::UnimplementedError("ParsePcd: not yet written");
}

}  // namespace primesh::io
