#include "input.h"

#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "exit_codes.h"

namespace primesh::cli {

std::optional<io::ReadResult> ReadInput(const std::string& path) {
  absl::StatusOr<io::ReadResult> result = io::ReadPointCloud(path);
  if (!result.ok()) {
    std::fprintf(stderr, "primesh: %s\n", std::string(result.status().message()).c_str());
    return std::nullopt;
  }
  return std::move(result).value();
}

int ReportFailure(std::string_view what, const absl::Status& status) {
  std::fprintf(stderr, "primesh: %s: %s\n", std::string(what).c_str(),
               std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kInvalidArgument ? kExitUsage : kExitFailed;
}

bool CreateOutputDirectory(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (!error) return true;
  ReportFailure(dir, absl::UnavailableError("cannot create the directory: " + error.message()));
  return false;
}

}  // namespace primesh::cli
