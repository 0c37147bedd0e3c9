// The arguments every processing subcommand shares:
// INPUT -o OUTPUT [--threads N] [--seed N] [--quiet].
#ifndef PRIMESH_CLIENT_JOB_ARGS_H_
#define PRIMESH_CLIENT_JOB_ARGS_H_

#include <cstdint>
#include <string>

#include "CLI/CLI.hpp"

namespace primesh::cli {

struct JobArgs {
  std::string input;
  std::string output;
  int threads = 0;
  uint64_t seed = 1;
  bool quiet = false;
};

// Adds INPUT, -o/--output (described by `output_help`), --threads, --seed and --quiet to `sub`.
inline void AddJobOptions(CLI::App& sub, JobArgs& args, const std::string& output_help) {
  sub.add_option("INPUT", args.input, "Point cloud (PLY, PCD, LAS, XYZ, PTS, CSV)")->required();
  sub.add_option("-o,--output", args.output, output_help)->required();
  sub.add_option("--threads", args.threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--seed", args.seed, "Seed of every random choice (same seed, same result)");
  sub.add_flag("--quiet", args.quiet, "Print nothing on stderr");
}

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_JOB_ARGS_H_
