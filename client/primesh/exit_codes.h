// The exit codes of `primesh`, which scripts rely on.
#ifndef PRIMESH_CLIENT_EXIT_CODES_H_
#define PRIMESH_CLIENT_EXIT_CODES_H_

namespace primesh::cli {

inline constexpr int kExitDone = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBadInput = 3;     // unreadable or invalid input
inline constexpr int kExitJobFailed = 4;    // a service job that failed or was cancelled
inline constexpr int kExitUnreachable = 5;  // the server cannot be reached

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_EXIT_CODES_H_
