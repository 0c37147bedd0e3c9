// Structured logs: one logfmt line per event on stderr ("ts=… event=request method=GetJob
// code=OK ms=0.4"), written whole so that lines of concurrent threads never interleave.
#ifndef PRIMESH_SERVER_LOG_H_
#define PRIMESH_SERVER_LOG_H_

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace primesh::server {

using LogField = std::pair<std::string_view, std::string>;

// Logs `fields` in order after ts=; values with spaces or quotes are quoted.
void LogEvent(std::initializer_list<LogField> fields);

// Silences LogEvent (tests that would otherwise print thousands of lines).
void SetLogEnabled(bool value);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_LOG_H_
