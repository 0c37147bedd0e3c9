// Early-return helpers for absl::Status and absl::StatusOr.
//
//   absl::StatusOr<Cloud> Load(const std::string& path) {
//     PRIMESH_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
//     PRIMESH_RETURN_IF_ERROR(CheckHeader(bytes));
//     return Parse(bytes);
//   }
#ifndef PRIMESH_CORE_STATUS_MACROS_H_
#define PRIMESH_CORE_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define PRIMESH_RETURN_IF_ERROR(expr)                                 \
  do {                                                                \
    if (absl::Status _status = (expr); !_status.ok()) return _status; \
  } while (0)

#define PRIMESH_STATUS_CONCAT_INNER(a, b) a##b
#define PRIMESH_STATUS_CONCAT(a, b) PRIMESH_STATUS_CONCAT_INNER(a, b)

#define PRIMESH_ASSIGN_OR_RETURN(lhs, expr) \
  PRIMESH_ASSIGN_OR_RETURN_IMPL(PRIMESH_STATUS_CONCAT(_status_or_, __LINE__), lhs, expr)

// `tmp` is the name being declared and `lhs` may be a declaration (`auto x`): neither can be
// parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define PRIMESH_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return std::move(tmp).status();      \
  lhs = std::move(tmp).value()
// NOLINTEND(bugprone-macro-parentheses)

#endif  // PRIMESH_CORE_STATUS_MACROS_H_
