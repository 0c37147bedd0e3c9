// primesh-server: the reconstruction service. `primesh-server --help` lists the flags.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <string_view>

#include "CLI/CLI.hpp"
#include "absl/strings/ascii.h"
#include "primesh/io/read.h"
#include "server/log.h"
#include "server/server.h"

namespace {

// The file's bytes into `out`, or false after saying why under the flag's name.
bool ReadFlagFile(std::string_view flag, const std::string& path, std::string& out) {
  absl::StatusOr<std::string> bytes = primesh::io::ReadFile(path);
  if (!bytes.ok()) {
    std::fprintf(stderr, "primesh-server: %.*s: %s\n", static_cast<int>(flag.size()), flag.data(),
                 std::string(bytes.status().message()).c_str());
    return false;
  }
  out = *std::move(bytes);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using primesh::server::ServerOptions;
  CLI::App app("primesh-server: the primesh reconstruction service (gRPC, primesh.v1)");
  ServerOptions options;
  std::string token_file, tls_cert, tls_key;
  int64_t max_upload_mib = options.jobs.max_upload_bytes >> 20;
  int test_delay_ms = 0;
  int job_timeout_s = 0;
  app.add_option("--listen", options.listen, "HOST:PORT to serve on (port 0 = any free port)")
      ->capture_default_str();
  app.add_option("--data-dir", options.data_dir, "Database and blobs (created when absent)")
      ->required();
  app.add_option("--auth-token-file", token_file,
                 "File holding the bearer token every call but health must carry");
  app.add_option("--tls-cert", tls_cert, "PEM certificate chain (with --tls-key)");
  app.add_option("--tls-key", tls_key, "PEM private key (with --tls-cert)");
  app.add_option("--metrics-listen", options.metrics_listen,
                 "HOST:PORT of the Prometheus /metrics endpoint");
  app.add_option("--workers", options.jobs.workers, "Jobs that run at once")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--threads-per-job", options.jobs.threads_per_job,
                 "Threads of one job (0 = cores / workers)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--max-queued", options.jobs.max_queued,
                 "Jobs that may wait; more is RESOURCE_EXHAUSTED")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--max-upload-mib", max_upload_mib, "Largest upload, MiB")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 30))
      ->capture_default_str();
  app.add_option("--max-points", options.jobs.max_points, "Most points of one cloud")
      ->capture_default_str();
  app.add_option("--max-attempts", options.jobs.max_attempts,
                 "Attempts of a job that crashes keep interrupting")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--job-timeout-s", job_timeout_s,
                 "A job running longer fails with DEADLINE_EXCEEDED (0 = no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  // For the crash and cancellation tests only: hold every job RUNNING this long.
  app.add_option("--test-job-delay-ms", test_delay_ms)->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.jobs.max_upload_bytes = max_upload_mib << 20;
  options.jobs.test_job_delay = absl::Milliseconds(test_delay_ms);
  options.jobs.job_timeout = absl::Seconds(job_timeout_s);
  if (!token_file.empty()) {
    if (!ReadFlagFile("--auth-token-file", token_file, options.auth_token)) return 2;
    absl::StripAsciiWhitespace(&options.auth_token);
    if (options.auth_token.empty()) {
      std::fprintf(stderr, "primesh-server: --auth-token-file %s: empty\n", token_file.c_str());
      return 2;
    }
  }
  if (!tls_cert.empty() && !ReadFlagFile("--tls-cert", tls_cert, options.tls_cert_pem)) return 2;
  if (!tls_key.empty() && !ReadFlagFile("--tls-key", tls_key, options.tls_key_pem)) return 2;

  // SIGTERM and SIGINT are taken by sigwait below, in every thread the server starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  absl::StatusOr<std::unique_ptr<primesh::server::Server>> server =
      primesh::server::Server::Start(options);
  if (!server.ok()) {
    std::fprintf(stderr, "primesh-server: %s\n", std::string(server.status().message()).c_str());
    return server.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  std::printf("listening on %s\n", (*server)->address().c_str());
  std::fflush(stdout);
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  primesh::server::LogEvent(
      {{"event", "signal"}, {"signal", signal_number == SIGTERM ? "SIGTERM" : "SIGINT"}});
  (*server)->Shutdown();
  server->reset();
  return 0;
}
