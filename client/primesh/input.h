// Reading the input cloud of a subcommand, with the messages and exit codes the CLI promises.
#ifndef PRIMESH_CLIENT_INPUT_H_
#define PRIMESH_CLIENT_INPUT_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "primesh/io/read.h"

namespace primesh::cli {

// The cloud at `path`, or nullopt after printing "primesh: <path>: <fault>" on stderr.
std::optional<io::ReadResult> ReadInput(const std::string& path);

// Prints "primesh: <what>: <status>" on stderr and returns the exit code for a failure after the
// input was read: kExitUsage for bad options (kInvalidArgument), kExitFailed otherwise.
int ReportFailure(std::string_view what, const absl::Status& status);

// Creates the output directory `dir` (and its parents); false after printing why it could not.
bool CreateOutputDirectory(const std::string& dir);

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_INPUT_H_
