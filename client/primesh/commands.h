// The subcommands of `primesh`. Each Register… adds its subcommand to `app`; when that
// subcommand is chosen, parsing sets `run` to the function that carries it out and returns the
// process's exit code (exit_codes.h).
#ifndef PRIMESH_CLIENT_COMMANDS_H_
#define PRIMESH_CLIENT_COMMANDS_H_

#include <functional>

#include "CLI/CLI.hpp"

namespace primesh::cli {

using RunFunction = std::function<int()>;

// primesh info INPUT: one JSON object describing the file.
void RegisterInfo(CLI::App& app, RunFunction& run);

// primesh estimate INPUT -o OUT.ply [--threads N] [--seed N] [--quiet]: §2.1 per point.
void RegisterEstimate(CLI::App& app, RunFunction& run);

// primesh detect INPUT -o DIR [--threads N] [--seed N] [--quiet]: §2.2, DIR/labels.ply and
// DIR/primitives.json.
void RegisterDetect(CLI::App& app, RunFunction& run);

void RegisterReconstruct(CLI::App& app, RunFunction& run);

// primesh submit / watch / fetch / cancel / list: the client of primesh-server (--server,
// --token-file). Exit codes as for reconstruct, plus 4 for a job that failed or was cancelled
// and 5 for a server that cannot be reached.
void RegisterServiceCommands(CLI::App& app, RunFunction& run);

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_COMMANDS_H_
