// primesh: the command-line tool. `primesh --help` lists the subcommands.
#include <cstdio>
#include <exception>

#include "CLI/CLI.hpp"
#include "commands.h"
#include "exit_codes.h"

namespace primesh::cli {
namespace {

int Main(int argc, char** argv) {
  CLI::App app("primesh: fitted primitives, boundary curves and a stitched mesh from a 3D scan");
  app.require_subcommand(1);
  app.set_version_flag("--version", "primesh 0.1.0");
  RunFunction run;
  RegisterInfo(app, run);
  RegisterEstimate(app, run);
  RegisterDetect(app, run);
  RegisterReconstruct(app, run);
  RegisterServiceCommands(app, run);
  // CLI11 answers `primesh unknown --help` with the top-level help and exit 0; scripts probe for a
  // subcommand that way, so an unknown one must fail first.
  if (argc > 1 && argv[1][0] != '-') {
    const auto subs =
        app.get_subcommands([&](CLI::App* sub) { return sub->get_name() == argv[1]; });
    if (subs.empty()) {
      std::fprintf(stderr, "primesh: unknown subcommand '%s'; see primesh --help\n", argv[1]);
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  try {
    return run ? run() : kExitUsage;
  } catch (const std::exception& e) {
    // The library reports through absl::Status; this only catches allocation failures and the
    // like, so that they end as a failure with a message rather than an abort.
    std::fprintf(stderr, "primesh: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace
}  // namespace primesh::cli

int main(int argc, char** argv) { return primesh::cli::Main(argc, argv); }
