#include "remote.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "exit_codes.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "primesh/io/read.h"
#include "progress.h"
#include "server/crc32c.h"
#include "server/sha256.h"

namespace primesh::cli {
namespace {

// The file's bytes into `out`, or false after saying why under the flag's name.
bool ReadFlagFile(std::string_view flag, const std::string& path, std::string& out) {
  absl::StatusOr<std::string> bytes = io::ReadFile(path);
  if (!bytes.ok()) {
    std::fprintf(stderr, "primesh: %.*s: %s\n", static_cast<int>(flag.size()), flag.data(),
                 std::string(bytes.status().message()).c_str());
    return false;
  }
  out = *std::move(bytes);
  return true;
}

}  // namespace

void AddRemoteOptions(CLI::App& sub, RemoteArgs& args) {
  sub.add_option("--server", args.server, "HOST:PORT of primesh-server")->capture_default_str();
  sub.add_option("--token-file", args.token_file, "File holding the bearer token");
  sub.add_option("--tls-ca", args.tls_ca, "PEM root certificates: connect with TLS");
}

std::optional<Remote> Remote::Connect(const RemoteArgs& args, int& exit_code) {
  Remote remote;
  remote.server_ = args.server;
  if (!args.token_file.empty()) {
    if (!ReadFlagFile("--token-file", args.token_file, remote.token_)) {
      exit_code = kExitUsage;
      return std::nullopt;
    }
    absl::StripAsciiWhitespace(&remote.token_);
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!args.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!ReadFlagFile("--tls-ca", args.tls_ca, ssl.pem_root_certs)) {
      exit_code = kExitUsage;
      return std::nullopt;
    }
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments channel_args;
  channel_args.SetMaxReceiveMessageSize(8 << 20);
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(args.server, credentials, channel_args);
  // Up to 10 s for a server that is starting, but a refused connection fails at once.
  const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(10);
  grpc_connectivity_state state = channel->GetState(true);
  while (state != GRPC_CHANNEL_READY && state != GRPC_CHANNEL_TRANSIENT_FAILURE &&
         channel->WaitForStateChange(state, deadline)) {
    state = channel->GetState(true);
  }
  if (state != GRPC_CHANNEL_READY) {
    std::fprintf(stderr, "primesh: cannot reach the server at %s\n", args.server.c_str());
    exit_code = kExitUnreachable;
    return std::nullopt;
  }
  remote.channel_ = channel;
  remote.stub_ = v1::Reconstruction::NewStub(channel);
  return remote;
}

std::unique_ptr<grpc::ClientContext> Remote::Context(std::chrono::seconds timeout) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  if (timeout.count() > 0) context->set_deadline(std::chrono::system_clock::now() + timeout);
  return context;
}

bool IsUnreachable(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::UNAVAILABLE;
}

int ReportRpcFailure(std::string_view what, const grpc::Status& status) {
  static constexpr const char* kNames[] = {"OK",
                                           "CANCELLED",
                                           "UNKNOWN",
                                           "INVALID_ARGUMENT",
                                           "DEADLINE_EXCEEDED",
                                           "NOT_FOUND",
                                           "ALREADY_EXISTS",
                                           "PERMISSION_DENIED",
                                           "RESOURCE_EXHAUSTED",
                                           "FAILED_PRECONDITION",
                                           "ABORTED",
                                           "OUT_OF_RANGE",
                                           "UNIMPLEMENTED",
                                           "INTERNAL",
                                           "UNAVAILABLE",
                                           "DATA_LOSS",
                                           "UNAUTHENTICATED"};
  const int code = status.error_code();
  std::fprintf(stderr, "primesh: %s: %s: %s\n", std::string(what).c_str(),
               code >= 0 && code <= 16 ? kNames[code] : "?", status.error_message().c_str());
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      return kExitUnreachable;
    case grpc::StatusCode::INVALID_ARGUMENT:
      return kExitUsage;
    default:
      return kExitFailed;
  }
}

int JobExitCode(const v1::Job& job) {
  if (job.state() == v1::Job::SUCCEEDED) return kExitDone;
  std::fprintf(stderr, "primesh: %s %s: %s\n", job.name().c_str(),
               v1::Job::State_Name(job.state()).c_str(), job.error().message().c_str());
  return kExitJobFailed;
}

grpc::Status WatchToEnd(Remote& remote, const std::string& job, bool quiet, v1::Job& final_job) {
  ProgressPrinter printer(quiet);
  ProgressCallback progress = printer.Callback();
  int lost = 0;
  for (;;) {
    std::unique_ptr<grpc::ClientContext> context = remote.Context(std::chrono::seconds(0));
    v1::WatchJobRequest request;
    request.set_name(job);
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader =
        remote.stub().WatchJob(context.get(), request);
    v1::Job snapshot;
    bool got = false;
    while (reader->Read(&snapshot)) {
      got = true;
      lost = 0;
      final_job = snapshot;
      if (progress && snapshot.state() == v1::Job::RUNNING &&
          !snapshot.progress().stage().empty() && snapshot.progress().stage() != "queued") {
        progress(snapshot.progress().stage(), snapshot.progress().stage_fraction());
      }
    }
    grpc::Status status = reader->Finish();
    if (status.ok() && got && IsTerminal(final_job.state())) {
      printer.Finish();
      return status;
    }
    // A server restart cuts the stream; the job lives on in its data dir. Retry for ~30 s.
    if ((IsUnreachable(status) || status.ok()) && ++lost <= 30) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      continue;
    }
    printer.Finish();
    return status.ok() ? grpc::Status(grpc::StatusCode::UNAVAILABLE, "the watch ended early")
                       : status;
  }
}

bool IsTerminal(v1::Job::State state) {
  return state == v1::Job::SUCCEEDED || state == v1::Job::FAILED || state == v1::Job::CANCELLED;
}

int FetchArtifacts(Remote& remote, const v1::Job& job, const std::string& dir, bool quiet) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    std::fprintf(stderr, "primesh: %s: cannot create the directory: %s\n", dir.c_str(),
                 error.message().c_str());
    return kExitFailed;
  }
  for (const v1::Artifact& artifact : job.result().artifacts()) {
    const std::string path = (std::filesystem::path(dir) / artifact.file_name()).string();
    const std::string temporary = path + ".part";
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::fprintf(stderr, "primesh: %s: cannot write\n", temporary.c_str());
      return kExitFailed;
    }
    std::unique_ptr<grpc::ClientContext> context = remote.Context(std::chrono::seconds(600));
    v1::ReadArtifactRequest request;
    request.set_job(job.name());
    request.set_kind(artifact.kind());
    std::unique_ptr<grpc::ClientReader<v1::ArtifactChunk>> reader =
        remote.stub().ReadArtifact(context.get(), request);
    server::Sha256 hash;
    int64_t received = 0;
    v1::ArtifactChunk chunk;
    bool corrupt = false;
    while (reader->Read(&chunk)) {
      if (chunk.offset() != received || server::Crc32c(chunk.data()) != chunk.crc32c()) {
        corrupt = true;
        context->TryCancel();
        break;
      }
      hash.Update(chunk.data());
      out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
      received += static_cast<int64_t>(chunk.data().size());
    }
    grpc::Status status = reader->Finish();
    out.close();
    if (corrupt || (status.ok() &&
                    (received != artifact.size_bytes() || hash.HexDigest() != artifact.sha256()))) {
      std::filesystem::remove(temporary, error);
      std::fprintf(stderr, "primesh: %s: the download is corrupt (checksum mismatch)\n",
                   artifact.file_name().c_str());
      return kExitFailed;
    }
    if (!status.ok()) {
      std::filesystem::remove(temporary, error);
      return ReportRpcFailure(absl::StrCat("ReadArtifact ", artifact.file_name()), status);
    }
    std::filesystem::rename(temporary, path, error);
    if (error) {
      std::fprintf(stderr, "primesh: %s: %s\n", path.c_str(), error.message().c_str());
      return kExitFailed;
    }
    if (!quiet)
      std::fprintf(stderr, "primesh: %s (%lld bytes)\n", path.c_str(),
                   static_cast<long long>(received));
  }
  return kExitDone;
}

}  // namespace primesh::cli
