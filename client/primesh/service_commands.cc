// primesh submit / watch / fetch / cancel / list: the client of primesh-server.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "commands.h"
#include "exit_codes.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/support/byte_buffer.h"
#include "progress.h"
#include "remote.h"
#include "server/crc32c.h"
#include "server/sha256.h"

namespace primesh::cli {
namespace {

struct SubmitArgs {
  RemoteArgs remote;
  std::string input;
  bool wait = false;
  std::string output;
  std::optional<uint64_t> seed;
  std::optional<int> threads;
  bool quiet = false;
  int64_t test_stop_after_bytes = -1;  // for the resume test: stop as if the link broke
};

std::string RandomRequestId() {
  std::random_device device;
  std::mt19937_64 random(device());
  return absl::StrCat(absl::Hex(random(), absl::kZeroPad16), absl::Hex(random(), absl::kZeroPad16));
}

// The committed size carried by an UploadOffsetMismatch detail, or -1.
int64_t CommittedSizeOf(const grpc::Status& status) {
  google::rpc::Status details;
  if (status.error_details().empty() || !details.ParseFromString(status.error_details())) return -1;
  for (const google::protobuf::Any& any : details.details()) {
    v1::UploadOffsetMismatch mismatch;
    if (any.UnpackTo(&mismatch)) return mismatch.committed_size();
  }
  return -1;
}

// Sends the file from the upload's committed size; resumes after a lost connection.
int Upload(Remote& remote, const SubmitArgs& args, int64_t size, v1::Upload& upload) {
  ProgressPrinter printer(args.quiet);
  ProgressCallback progress = printer.Callback();
  std::ifstream in(args.input, std::ios::binary);
  std::vector<char> buffer(upload.chunk_size() > 0 ? upload.chunk_size() : 1 << 20);
  int retries = 0;
  int64_t sent_this_run = 0;
  while (upload.state() != v1::Upload::COMPLETE) {
    int64_t offset = upload.committed_size();
    if (offset > 0 && !args.quiet) {
      printer.Finish();
      std::fprintf(stderr, "primesh: resuming %s at byte %lld of %lld\n", upload.name().c_str(),
                   static_cast<long long>(offset), static_cast<long long>(size));
    }
    std::unique_ptr<grpc::ClientContext> context = remote.Context(std::chrono::seconds(0));
    v1::Upload reply;
    std::unique_ptr<grpc::ClientWriter<v1::WriteUploadRequest>> writer =
        remote.stub().WriteUpload(context.get(), &reply);
    in.clear();
    in.seekg(offset);
    bool stream_ok = true;
    while (offset < size) {
      const int64_t n = std::min<int64_t>(static_cast<int64_t>(buffer.size()), size - offset);
      if (args.test_stop_after_bytes >= 0 && sent_this_run + n > args.test_stop_after_bytes) {
        writer->WritesDone();
        writer->Finish();
        printer.Finish();
        std::fprintf(stderr, "primesh: upload stopped after %lld bytes (--test-stop-after-bytes)\n",
                     static_cast<long long>(sent_this_run));
        return kExitFailed;
      }
      in.read(buffer.data(), n);
      if (in.gcount() != n) {
        std::fprintf(stderr, "primesh: %s: changed while it was being sent\n", args.input.c_str());
        return kExitBadInput;
      }
      v1::WriteUploadRequest request;
      request.set_name(upload.name());
      request.set_write_offset(offset);
      request.set_data(buffer.data(), static_cast<size_t>(n));
      request.set_crc32c(server::Crc32c(request.data()));
      if (!writer->Write(request)) {
        stream_ok = false;
        break;
      }
      offset += n;
      sent_this_run += n;
      if (progress) progress("upload", static_cast<double>(offset) / static_cast<double>(size));
    }
    if (stream_ok) writer->WritesDone();
    grpc::Status status = writer->Finish();
    if (status.ok()) {
      upload = reply;
      if (upload.state() != v1::Upload::COMPLETE) {
        std::fprintf(stderr, "primesh: the server stored %lld of %lld bytes\n",
                     static_cast<long long>(upload.committed_size()), static_cast<long long>(size));
        return kExitFailed;
      }
      break;
    }
    if (status.error_code() == grpc::StatusCode::DATA_LOSS) {
      printer.Finish();
      return ReportRpcFailure("upload", status);
    }
    const bool resumable = IsUnreachable(status) ||
                           status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
                           status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
    if (!resumable || ++retries > 20) {
      printer.Finish();
      return ReportRpcFailure("upload", status);
    }
    if (const int64_t committed = CommittedSizeOf(status); committed >= 0) {
      upload.set_committed_size(committed);
      continue;
    }
    // Ask the server where it stands (it may have been restarted), with a backoff.
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(200 * retries, 2000)));
    std::unique_ptr<grpc::ClientContext> query_context = remote.Context(std::chrono::seconds(10));
    v1::QueryUploadRequest query;
    query.set_name(upload.name());
    v1::Upload current;
    if (remote.stub().QueryUpload(query_context.get(), query, &current).ok()) upload = current;
  }
  printer.Finish();
  return kExitDone;
}

int RunSubmit(const SubmitArgs& args) {
  std::error_code error;
  const auto size = std::filesystem::file_size(args.input, error);
  if (error || size == 0) {
    std::fprintf(stderr, "primesh: %s: %s\n", args.input.c_str(),
                 error ? error.message().c_str() : "the file is empty");
    return kExitBadInput;
  }
  absl::StatusOr<std::string> sha = server::Sha256File(args.input);
  if (!sha.ok()) {
    std::fprintf(stderr, "primesh: %s\n", std::string(sha.status().message()).c_str());
    return kExitBadInput;
  }
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;

  // The same file gives the same upload, so that running submit again resumes a broken upload.
  v1::StartUploadRequest start;
  start.set_size_bytes(static_cast<int64_t>(size));
  start.set_sha256(*sha);
  start.set_file_name(std::filesystem::path(args.input).filename().string());
  start.set_request_id(absl::StrCat("sha256:", *sha, ":", size));
  v1::Upload upload;
  {
    std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(30));
    grpc::Status status = remote->stub().StartUpload(context.get(), start, &upload);
    if (!status.ok()) return ReportRpcFailure("StartUpload", status);
  }
  if (int code = Upload(*remote, args, static_cast<int64_t>(size), upload); code != kExitDone) {
    return code;
  }

  v1::CreateJobRequest create;
  create.set_upload(upload.name());
  create.set_request_id(RandomRequestId());
  if (args.seed) create.mutable_options()->set_seed(*args.seed);
  if (args.threads) create.mutable_options()->set_threads(*args.threads);
  v1::Job job;
  for (int attempt = 0;; ++attempt) {
    // Retried with the same request_id: a job created by a call whose reply was lost is returned.
    std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(30));
    grpc::Status status = remote->stub().CreateJob(context.get(), create, &job);
    if (status.ok()) break;
    if (!IsUnreachable(status) || attempt >= 5) return ReportRpcFailure("CreateJob", status);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (args.wait) {
    if (!args.quiet) std::fprintf(stderr, "primesh: %s queued\n", job.name().c_str());
    v1::Job final_job;
    grpc::Status status = WatchToEnd(*remote, job.name(), args.quiet, final_job);
    if (!status.ok()) {
      const int code = ReportRpcFailure("WatchJob", status);
      std::printf("%s\n", job.name().c_str());
      return code;
    }
    int code = JobExitCode(final_job);
    if (code == kExitDone && !args.output.empty()) {
      code = FetchArtifacts(*remote, final_job, args.output, args.quiet);
    }
    std::printf("%s\n", job.name().c_str());
    return code;
  }
  std::printf("%s\n", job.name().c_str());
  return kExitDone;
}

struct JobNameArgs {
  RemoteArgs remote;
  std::string job;
  std::string output;
  bool quiet = false;
};

std::string JobName(const std::string& arg) {
  return arg.starts_with("jobs/") ? arg : "jobs/" + arg;
}

int RunWatch(const JobNameArgs& args) {
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;
  v1::Job job;
  grpc::Status status = WatchToEnd(*remote, JobName(args.job), args.quiet, job);
  if (!status.ok()) return ReportRpcFailure("WatchJob", status);
  if (!args.quiet) {
    std::fprintf(stderr, "primesh: %s %s\n", job.name().c_str(),
                 v1::Job::State_Name(job.state()).c_str());
  }
  return JobExitCode(job);
}

int RunFetch(const JobNameArgs& args) {
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;
  v1::GetJobRequest request;
  request.set_name(JobName(args.job));
  v1::Job job;
  std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(30));
  if (grpc::Status s = remote->stub().GetJob(context.get(), request, &job); !s.ok()) {
    return ReportRpcFailure("GetJob", s);
  }
  if (!IsTerminal(job.state())) {
    std::fprintf(stderr, "primesh: %s is %s; `primesh watch %s` waits for it\n", job.name().c_str(),
                 v1::Job::State_Name(job.state()).c_str(), job.name().c_str());
    return kExitFailed;
  }
  if (int code = JobExitCode(job); code != kExitDone) return code;
  return FetchArtifacts(*remote, job, args.output, args.quiet);
}

int RunCancel(const JobNameArgs& args) {
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;
  v1::CancelJobRequest request;
  request.set_name(JobName(args.job));
  v1::Job job;
  std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(30));
  if (grpc::Status s = remote->stub().CancelJob(context.get(), request, &job); !s.ok()) {
    return ReportRpcFailure("CancelJob", s);
  }
  std::printf("%s %s\n", job.name().c_str(), v1::Job::State_Name(job.state()).c_str());
  return kExitDone;
}

struct ListArgs {
  RemoteArgs remote;
  std::string filter;
};

int RunList(const ListArgs& args) {
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;
  v1::ListJobsRequest request;
  request.set_filter(args.filter);
  request.set_page_size(200);
  for (;;) {
    v1::ListJobsResponse response;
    std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(30));
    if (grpc::Status s = remote->stub().ListJobs(context.get(), request, &response); !s.ok()) {
      return ReportRpcFailure("ListJobs", s);
    }
    for (const v1::Job& job : response.jobs()) {
      std::printf("%s\t%s\t%3d%%\t%s\t%s\n", job.name().c_str(),
                  v1::Job::State_Name(job.state()).c_str(),
                  static_cast<int>(std::lround(job.progress().fraction() * 100)),
                  job.upload().c_str(), job.error().message().c_str());
    }
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  return kExitDone;
}

struct HealthArgs {
  RemoteArgs remote;
  std::string service;
};

// grpc.health.v1.Health/Check through the generic stub, with the two messages encoded by hand
// (HealthCheckRequest{service = 1}, HealthCheckResponse{status = 1}, SERVING = 1): the
// container's HEALTHCHECK, without a separate probe binary.
int RunHealth(const HealthArgs& args) {
  int exit_code = kExitDone;
  std::optional<Remote> remote = Remote::Connect(args.remote, exit_code);
  if (!remote) return exit_code;
  std::string request;
  if (!args.service.empty()) {
    request.push_back(0x0A);
    request.push_back(static_cast<char>(args.service.size()));  // names are short
    request += args.service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer request_buffer(&slice, 1);
  grpc::ByteBuffer response_buffer;
  std::unique_ptr<grpc::ClientContext> context = remote->Context(std::chrono::seconds(5));
  grpc::GenericStub stub(remote->channel());
  std::promise<grpc::Status> done;
  stub.UnaryCall(context.get(), "/grpc.health.v1.Health/Check", grpc::StubOptions(),
                 &request_buffer, &response_buffer,
                 [&done](const grpc::Status& status) { done.set_value(status); });
  grpc::Status status = done.get_future().get();
  if (!status.ok()) return ReportRpcFailure("health", status);
  std::vector<grpc::Slice> slices;
  response_buffer.Dump(&slices);
  std::string response;
  for (const grpc::Slice& s : slices)
    response.append(reinterpret_cast<const char*>(s.begin()), s.size());
  const bool serving = response == std::string("\x08\x01", 2);
  std::printf("%s\n", serving ? "SERVING" : "NOT_SERVING");
  return serving ? kExitDone : kExitFailed;
}

}  // namespace

void RegisterServiceCommands(CLI::App& app, RunFunction& run) {
  {
    auto args = std::make_shared<SubmitArgs>();
    CLI::App* sub = app.add_subcommand(
        "submit", "Upload a scan to primesh-server and queue a job; prints jobs/ID last");
    sub->add_option("INPUT", args->input, "Point cloud (PLY, PCD, LAS, XYZ, PTS, CSV)")->required();
    AddRemoteOptions(*sub, args->remote);
    sub->add_flag("--wait", args->wait, "Watch the job to its end and fetch its artifacts");
    sub->add_option("-o,--output", args->output, "With --wait: the directory for the artifacts");
    sub->add_option("--seed", args->seed, "Seed of every random choice");
    sub->add_option("--threads", args->threads, "Threads for the job (at most the server's)")
        ->check(CLI::NonNegativeNumber);
    sub->add_flag("--quiet", args->quiet, "No progress on stderr");
    sub->add_option("--test-stop-after-bytes", args->test_stop_after_bytes)->group("");
    sub->callback([&run, args] {
      if (!args->output.empty() && !args->wait) {
        throw CLI::ValidationError("-o", "needs --wait");
      }
      run = [args] { return RunSubmit(*args); };
    });
  }
  auto job_command = [&](const char* name, const char* help, bool with_output,
                         int (*function)(const JobNameArgs&)) {
    auto args = std::make_shared<JobNameArgs>();
    CLI::App* sub = app.add_subcommand(name, help);
    sub->add_option("JOB", args->job, "jobs/ID (or ID)")->required();
    AddRemoteOptions(*sub, args->remote);
    if (with_output) {
      sub->add_option("-o,--output", args->output, "Directory for the artifacts")->required();
    }
    sub->add_flag("--quiet", args->quiet, "No progress on stderr");
    sub->callback([&run, args, function] { run = [args, function] { return function(*args); }; });
  };
  job_command("watch", "Progress of a job until it ends; exit 0 only when it succeeded", false,
              RunWatch);
  job_command("fetch", "Download every artifact of a succeeded job into -o DIR", true, RunFetch);
  job_command("cancel", "Cancel a job (best effort; it ends CANCELLED)", false, RunCancel);
  {
    auto args = std::make_shared<ListArgs>();
    CLI::App* sub = app.add_subcommand("list", "The server's jobs, newest first");
    AddRemoteOptions(*sub, args->remote);
    sub->add_option("--filter", args->filter, "e.g. \"state = RUNNING OR state = QUEUED\"");
    sub->callback([&run, args] { run = [args] { return RunList(*args); }; });
  }
  {
    auto args = std::make_shared<HealthArgs>();
    CLI::App* sub = app.add_subcommand(
        "health", "The server's gRPC health status: exit 0 when SERVING (container probes)");
    AddRemoteOptions(*sub, args->remote);
    sub->add_option("--service", args->service, "A service name (default: the whole server)");
    sub->callback([&run, args] { run = [args] { return RunHealth(*args); }; });
  }
}

}  // namespace primesh::cli
