// The exit codes of `primesh`, which scripts rely on.
#ifndef PRIMESH_CLIENT_EXIT_CODES_H_
#define PRIMESH_CLIENT_EXIT_CODES_H_

namespace primesh::cli {

inline constexpr int kExitDone = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBadInput = 3;  // unreadable or invalid input

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_EXIT_CODES_H_
