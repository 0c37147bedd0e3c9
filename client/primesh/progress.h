// Progress on stderr for the command-line tool: a redrawn bar on a terminal, a plain line per
// tenth of a stage otherwise (logs, CI), nothing when quiet.
#ifndef PRIMESH_CLIENT_PROGRESS_H_
#define PRIMESH_CLIENT_PROGRESS_H_

#include <string>
#include <string_view>

#include "primesh/core/run_context.h"

namespace primesh::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet);
  ~ProgressPrinter();

  // A callback for RunContextOptions::progress; the printer must outlive the context.
  ProgressCallback Callback();

  // Ends a bar line on a terminal, so that later messages start on a line of their own.
  void Finish();

 private:
  void Report(std::string_view stage, double fraction);

  bool quiet_;
  bool terminal_;
  bool bar_open_ = false;
  std::string stage_;
  int last_step_ = -1;
};

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_PROGRESS_H_
