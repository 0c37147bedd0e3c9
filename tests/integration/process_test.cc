// The service as processes: build/bin/primesh-server on 127.0.0.1 port 0 with a temporary data
// dir, driven by build/bin/primesh (and by the stub where a test must act mid-flight): the
// client's whole flow and exit codes, kill -9 during a job and during an upload, SIGTERM.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/crc32c.h"
#include "server/sha256.h"
#include "tests/integration/service_env.h"

extern char** environ;

namespace primesh::testing_service {
namespace {

using ::testing::HasSubstr;

struct Output {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `argv` to its end (killed after `timeout`), capturing stdout and stderr via files.
Output RunProcess(const std::vector<std::string>& argv, const std::string& dir,
                  std::chrono::seconds timeout = std::chrono::seconds(60)) {
  static int counter = 0;
  const std::string out_path = dir + "/run-" + std::to_string(counter) + ".out";
  const std::string err_path = dir + "/run-" + std::to_string(counter++) + ".err";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid;
  Output result;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) != 0) return result;
  posix_spawn_file_actions_destroy(&actions);
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFileBytes(out_path);
  result.err = ReadFileBytes(err_path);
  return result;
}

std::string LastLine(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

// primesh-server as a child process; the address from its first stdout line.
class ServerProcess {
 public:
  ServerProcess(const std::string& data_dir, const std::string& log_dir,
                std::vector<std::string> extra = {}) {
    int pipe_fds[2];
    if (pipe(pipe_fds) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    const std::string log = log_dir + "/server-" + std::to_string(++count_) + ".log";
    posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv = {
        PRIMESH_SERVER_BINARY, "--listen", "127.0.0.1:0", "--data-dir", data_dir,
        "--threads-per-job",   "1"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(pipe_fds[1]);
    if (rc != 0) {
      pid_ = -1;
      close(pipe_fds[0]);
      return;
    }
    // The first line, read byte by byte with a bound on the wait.
    std::string line;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    fcntl(pipe_fds[0], F_SETFL, O_NONBLOCK);
    while (std::chrono::steady_clock::now() < end) {
      char c;
      const ssize_t n = read(pipe_fds[0], &c, 1);
      if (n == 1) {
        if (c == '\n') break;
        line.push_back(c);
      } else if (n == 0) {
        break;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    close(pipe_fds[0]);
    if (line.starts_with("listening on ")) address_ = line.substr(13);
  }
  ~ServerProcess() { Kill(SIGKILL); }

  const std::string& address() const { return address_; }
  // Sends `signal` and waits (bounded) for the exit; the exit code, -1 for a signal death.
  int Kill(int signal) {
    if (pid_ <= 0) return -1;
    kill(pid_, signal);
    int status = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  static inline int count_ = 0;
  pid_t pid_ = -1;
  std::string address_;
};

class ProcessTest : public ::testing::Test {
 protected:
  std::string Data() const { return dir_.path() + "/data"; }
  std::string Scan(int points, size_t min_bytes = 0) {
    std::string path = dir_.path() + "/box" + std::to_string(points) + ".xyz";
    WriteFile(path, BoxScanText(points, 4, min_bytes));
    return path;
  }
  Output Client(std::vector<std::string> args) {
    args.insert(args.begin(), PRIMESH_CLIENT_BINARY);
    return RunProcess(args, dir_.path());
  }
  TempDir dir_;
};

TEST_F(ProcessTest, SubmitWaitFetchWatchListCancel) {
  ServerProcess server(Data(), dir_.path());
  ASSERT_FALSE(server.address().empty());
  const std::string out = dir_.path() + "/out";
  Output submit = Client(
      {"submit", Scan(3000), "--wait", "-o", out, "--server", server.address(), "--seed", "3"});
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  const std::string job = LastLine(submit.out);
  EXPECT_THAT(job, ::testing::StartsWith("jobs/"));
  for (const char* f : {"labels.ply", "primitives.json", "report.json", "curves.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  // The service's result is the local tool's, byte for byte (report.json names the input
  // differently).
  const std::string local = dir_.path() + "/local";
  Output reconstruct = Client({"reconstruct", dir_.path() + "/box3000.xyz", "-o", local, "--seed",
                               "3", "--threads", "1", "--quiet"});
  ASSERT_EQ(reconstruct.exit_code, 0) << reconstruct.err;
  EXPECT_EQ(ReadFileBytes(out + "/primitives.json"), ReadFileBytes(local + "/primitives.json"));
  EXPECT_EQ(ReadFileBytes(out + "/labels.ply"), ReadFileBytes(local + "/labels.ply"));
  EXPECT_EQ(ReadFileBytes(out + "/curves.json"), ReadFileBytes(local + "/curves.json"));
  EXPECT_EQ(Client({"health", "--server", server.address()}).exit_code, 0);
  const std::string fetched = dir_.path() + "/fetched";
  Output fetch = Client({"fetch", job, "-o", fetched, "--server", server.address()});
  ASSERT_EQ(fetch.exit_code, 0) << fetch.err;
  EXPECT_EQ(ReadFileBytes(fetched + "/primitives.json"), ReadFileBytes(out + "/primitives.json"));
  EXPECT_EQ(Client({"watch", job, "--server", server.address()}).exit_code, 0);
  Output list = Client({"list", "--server", server.address()});
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_THAT(list.out, HasSubstr(job + "\tSUCCEEDED"));
  EXPECT_EQ(Client({"cancel", job, "--server", server.address()}).exit_code, 0);
}

TEST_F(ProcessTest, FailedOrCancelledJobIsExit4AndNoServerIsExit5) {
  ServerProcess server(Data(), dir_.path(), {"--test-job-delay-ms", "20000"});
  ASSERT_FALSE(server.address().empty());
  Output submit = Client({"submit", Scan(500), "--server", server.address()});
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  const std::string job = LastLine(submit.out);
  EXPECT_EQ(Client({"cancel", job, "--server", server.address()}).exit_code, 0);
  EXPECT_EQ(Client({"watch", job, "--server", server.address()}).exit_code, 4);
  EXPECT_EQ(
      Client({"fetch", job, "-o", dir_.path() + "/x", "--server", server.address()}).exit_code, 4);
  // A text file that is not a cloud fails the job: exit 4 from submit --wait.
  const std::string bad = dir_.path() + "/bad.xyz";
  WriteFile(bad, "1 2\n3 4\n");
  ServerProcess fast(dir_.path() + "/data2", dir_.path());
  Output failed = Client({"submit", bad, "--wait", "--server", fast.address()});
  EXPECT_EQ(failed.exit_code, 4) << failed.err;
  // Nothing listens on port 1.
  EXPECT_EQ(Client({"list", "--server", "127.0.0.1:1"}).exit_code, 5);
}

TEST_F(ProcessTest, WrongOrMissingTokenIsRejected) {
  const std::string token = dir_.path() + "/token";
  WriteFile(token, "t0ken\n");
  const std::string wrong = dir_.path() + "/wrong";
  WriteFile(wrong, "other\n");
  ServerProcess server(Data(), dir_.path(), {"--auth-token-file", token});
  ASSERT_FALSE(server.address().empty());
  Output none = Client({"list", "--server", server.address()});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_THAT(none.err, HasSubstr("UNAUTHENTICATED"));
  EXPECT_EQ(Client({"list", "--server", server.address(), "--token-file", wrong}).exit_code, 1);
  Output ok =
      Client({"submit", Scan(500), "--wait", "--server", server.address(), "--token-file", token});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST_F(ProcessTest, KillDuringAJobThenRestartFinishesIt) {
  std::string job;
  {
    ServerProcess server(Data(), dir_.path(), {"--test-job-delay-ms", "20000"});
    ASSERT_FALSE(server.address().empty());
    Output submit = Client({"submit", Scan(1500), "--server", server.address()});
    ASSERT_EQ(submit.exit_code, 0) << submit.err;
    job = LastLine(submit.out);
    auto stub = Connect(server.address());
    ASSERT_TRUE(WaitForState(*stub, job, v1::Job::RUNNING));
    server.Kill(SIGKILL);
  }
  ServerProcess restarted(Data(), dir_.path());
  ASSERT_FALSE(restarted.address().empty());
  auto stub = Connect(restarted.address());
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub, job, snapshots).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::SUCCEEDED) << snapshots.back().error().message();
  EXPECT_EQ(snapshots.back().attempt(), 2);  // the killed attempt counts
  // A finished result survives another kill -9.
  restarted.Kill(SIGKILL);
  ServerProcess again(Data(), dir_.path());
  const std::string out = dir_.path() + "/after";
  Output fetch = Client({"fetch", job, "-o", out, "--server", again.address()});
  EXPECT_EQ(fetch.exit_code, 0) << fetch.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/report.json"));
}

TEST_F(ProcessTest, KillDuringAnUploadKeepsEveryAcknowledgedByte) {
  const std::string scan = Scan(1500, (5 << 20) / 2);  // 2.5 MiB: three chunks
  const std::string bytes = ReadFileBytes(scan);
  const std::string sha = server::Sha256Hex(bytes);
  std::string upload_name;
  constexpr int64_t kChunk = 1 << 20;
  {
    ServerProcess server(Data(), dir_.path());
    ASSERT_FALSE(server.address().empty());
    auto stub = Connect(server.address());
    // As `primesh submit` starts it, so that its rerun finds the same upload.
    v1::StartUploadRequest start;
    start.set_size_bytes(static_cast<int64_t>(bytes.size()));
    start.set_sha256(sha);
    start.set_file_name("box.xyz");
    start.set_request_id("sha256:" + sha + ":" + std::to_string(bytes.size()));
    v1::Upload upload;
    ASSERT_TRUE(stub->StartUpload(Context().get(), start, &upload).ok());
    upload_name = upload.name();
    for (int i = 0; i < 2; ++i) {  // two acknowledged chunks
      v1::WriteUploadChunkRequest request;
      request.set_name(upload.name());
      request.set_write_offset(i * kChunk);
      request.set_data(bytes.substr(i * kChunk, kChunk));
      request.set_crc32c(server::Crc32c(request.data()));
      ASSERT_TRUE(stub->WriteUploadChunk(Context().get(), request, &upload).ok());
    }
    server.Kill(SIGKILL);
  }
  ServerProcess restarted(Data(), dir_.path());
  ASSERT_FALSE(restarted.address().empty());
  auto stub = Connect(restarted.address());
  v1::QueryUploadRequest query;
  query.set_name(upload_name);
  v1::Upload upload;
  ASSERT_TRUE(stub->QueryUpload(Context().get(), query, &upload).ok());
  EXPECT_EQ(upload.committed_size(), 2 * kChunk);
  Output submit = Client({"submit", scan, "--wait", "--server", restarted.address()});
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  EXPECT_THAT(submit.err, HasSubstr("resuming " + upload_name + " at byte 2097152"));
}

TEST_F(ProcessTest, ClientResumesItsOwnInterruptedUpload) {
  ServerProcess server(Data(), dir_.path());
  const std::string scan = Scan(1000, 3 << 20);
  Output first =
      Client({"submit", scan, "--server", server.address(), "--test-stop-after-bytes", "2097152"});
  EXPECT_EQ(first.exit_code, 1);
  Output second = Client({"submit", scan, "--wait", "--server", server.address()});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_THAT(second.err, HasSubstr("at byte 2097152"));
}

TEST_F(ProcessTest, AJobInterruptedMoreThanMaxAttemptsFails) {
  std::string job;
  {
    ServerProcess server(Data(), dir_.path(),
                         {"--test-job-delay-ms", "20000", "--max-attempts", "1"});
    ASSERT_FALSE(server.address().empty());
    Output submit = Client({"submit", Scan(500), "--server", server.address()});
    ASSERT_EQ(submit.exit_code, 0) << submit.err;
    job = LastLine(submit.out);
    auto stub = Connect(server.address());
    ASSERT_TRUE(WaitForState(*stub, job, v1::Job::RUNNING));
    server.Kill(SIGKILL);
  }
  ServerProcess restarted(Data(), dir_.path(), {"--max-attempts", "1"});
  auto stub = Connect(restarted.address());
  v1::GetJobRequest get;
  get.set_name(job);
  v1::Job failed;
  ASSERT_TRUE(stub->GetJob(Context().get(), get, &failed).ok());
  EXPECT_EQ(failed.state(), v1::Job::FAILED);
  EXPECT_EQ(failed.error().code(), static_cast<int>(grpc::StatusCode::ABORTED));
  EXPECT_THAT(failed.error().message(), HasSubstr("interrupted"));
}

// A free loopback port (bound and released; the server binds it right after), or 0 when the
// system gives none.
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  const bool bound = bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
                     getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  close(fd);
  return bound ? ntohs(address.sin_port) : 0;
}

// The response (headers and body) of GET `path` from `host_port`, HTTP/1.0, bounded to 10 s.
std::string HttpGet(const std::string& host_port, const std::string& path) {
  const size_t colon = host_port.rfind(':');
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  timeval timeout{.tv_sec = 10, .tv_usec = 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(std::stoi(host_port.substr(colon + 1))));
  inet_pton(AF_INET, host_port.substr(0, colon).c_str(), &address.sin_addr);
  std::string response;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0) {
    const std::string request = "GET " + path + " HTTP/1.0\r\nHost: " + host_port + "\r\n\r\n";
    if (write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size())) {
      char buffer[4096];
      ssize_t n;
      while ((n = read(fd, buffer, sizeof(buffer))) > 0) response.append(buffer, n);
    }
  }
  close(fd);
  return response;
}

TEST_F(ProcessTest, PrometheusMetricsCountRequestsJobsAndUploadBytes) {
  const int port = FreePort();
  ASSERT_NE(port, 0) << "no free loopback port";
  const std::string metrics = "127.0.0.1:" + std::to_string(port);
  ServerProcess server(Data(), dir_.path(), {"--metrics-listen", metrics});
  ASSERT_FALSE(server.address().empty());
  ASSERT_EQ(Client({"submit", Scan(500), "--wait", "--server", server.address()}).exit_code, 0);
  const std::string scrape = HttpGet(metrics, "/metrics");
  ASSERT_THAT(scrape, HasSubstr("200 OK"));
  EXPECT_THAT(scrape, HasSubstr("primesh_requests_total{code=\"OK\",method=\"CreateJob\"} 1"));
  EXPECT_THAT(scrape, HasSubstr("primesh_jobs{state=\"SUCCEEDED\"} 1"));
  EXPECT_THAT(scrape, HasSubstr("primesh_queue_depth 0"));
  EXPECT_THAT(scrape, HasSubstr("primesh_stage_duration_seconds_count{stage=\"detect\"} 1"));
  EXPECT_THAT(scrape, HasSubstr("primesh_upload_bytes_total"));
  EXPECT_THAT(scrape, HasSubstr("primesh_request_duration_seconds_bucket"));
}

TEST_F(ProcessTest, SigtermExitsZeroAndTheRunningJobRunsAfterRestart) {
  std::string job;
  {
    ServerProcess server(Data(), dir_.path(), {"--test-job-delay-ms", "20000"});
    ASSERT_FALSE(server.address().empty());
    Output submit = Client({"submit", Scan(800), "--server", server.address()});
    ASSERT_EQ(submit.exit_code, 0) << submit.err;
    job = LastLine(submit.out);
    auto stub = Connect(server.address());
    ASSERT_TRUE(WaitForState(*stub, job, v1::Job::RUNNING));
    EXPECT_EQ(server.Kill(SIGTERM), 0);
  }
  ServerProcess restarted(Data(), dir_.path());
  Output watch = Client({"watch", job, "--server", restarted.address()});
  EXPECT_EQ(watch.exit_code, 0) << watch.err;
}

}  // namespace
}  // namespace primesh::testing_service
