#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace primesh::cli {

ProgressPrinter::ProgressPrinter(bool quiet) : quiet_(quiet), terminal_(::isatty(2) == 1) {}

ProgressPrinter::~ProgressPrinter() { Finish(); }

ProgressCallback ProgressPrinter::Callback() {
  if (quiet_) return {};
  return [this](std::string_view stage, double fraction) { Report(stage, fraction); };
}

void ProgressPrinter::Report(std::string_view stage, double fraction) {
  if (stage != stage_) {
    Finish();
    stage_ = std::string(stage);
    last_step_ = -1;
  }
  // A bar redraws per percent; a log line appears per ten percent.
  const int step = static_cast<int>(fraction * (terminal_ ? 100 : 10));
  if (step == last_step_) return;
  last_step_ = step;
  if (terminal_) {
    constexpr int kWidth = 40;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r%-12s [%s%s] %3d%%", stage_.c_str(), std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), static_cast<int>(fraction * 100));
    bar_open_ = true;
  } else {
    std::fprintf(stderr, "%s %d%%\n", stage_.c_str(), step * 10);
  }
  std::fflush(stderr);
}

void ProgressPrinter::Finish() {
  if (bar_open_) std::fputc('\n', stderr);
  bar_open_ = false;
}

}  // namespace primesh::cli
