// What the service subcommands (submit, watch, fetch, cancel, list) share: --server and
// --token-file, the channel with the bearer token, and the exit code of a failed call.
#ifndef PRIMESH_CLIENT_REMOTE_H_
#define PRIMESH_CLIENT_REMOTE_H_

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "CLI/CLI.hpp"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/support/status.h"
#include "primesh/v1/reconstruction_service.grpc.pb.h"

namespace primesh::cli {

struct RemoteArgs {
  std::string server = "127.0.0.1:50051";
  std::string token_file;
  std::string tls_ca;  // PEM roots; set = TLS
};

void AddRemoteOptions(CLI::App& sub, RemoteArgs& args);

class Remote {
 public:
  // Reads the token and connects (waiting up to 10 s). nullopt after printing why; `exit_code`
  // is then 5 for a server that cannot be reached, 2 for a bad option.
  static std::optional<Remote> Connect(const RemoteArgs& args, int& exit_code);

  v1::Reconstruction::Stub& stub() { return *stub_; }
  // A context with the token and, unless zero, a deadline.
  std::unique_ptr<grpc::ClientContext> Context(
      std::chrono::seconds timeout = std::chrono::seconds(60)) const;
  const std::string& server() const { return server_; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }

 private:
  std::string server_;
  std::string token_;
  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<v1::Reconstruction::Stub> stub_;
};

// Prints "primesh: <what>: <code>: <message>" and returns the exit code: 5 unreachable
// (UNAVAILABLE), 2 INVALID_ARGUMENT, 3 DATA_LOSS of the input, 1 otherwise.
int ReportRpcFailure(std::string_view what, const grpc::Status& status);

bool IsUnreachable(const grpc::Status& status);

bool IsTerminal(v1::Job::State state);

// Watches `job` to its end with a progress printer; the final snapshot, or the failed call's
// status (after retrying a lost connection for a while).
grpc::Status WatchToEnd(Remote& remote, const std::string& job, bool quiet, v1::Job& final_job);

// Downloads every artifact of the succeeded `job` into `dir` (created), each verified (crc32c
// per chunk, sha256 whole) and renamed into place. Returns the exit code.
int FetchArtifacts(Remote& remote, const v1::Job& job, const std::string& dir, bool quiet);

// The exit code for a job's final state: 0 succeeded, 4 failed or cancelled (after printing
// the error).
int JobExitCode(const v1::Job& job);

}  // namespace primesh::cli

#endif  // PRIMESH_CLIENT_REMOTE_H_
