// The service in-process: a real primesh::server::Server on 127.0.0.1 port 0 with a temporary
// data dir, driven through the generated client stub. Every call carries a deadline.
#include <thread>

#include "gmock/gmock.h"
#include "google/rpc/status.pb.h"
#include "gtest/gtest.h"
#include "server/crc32c.h"
#include "server/log.h"
#include "server/server.h"
#include "server/sha256.h"
#include "tests/integration/service_env.h"

namespace primesh::testing_service {
namespace {

using ::testing::HasSubstr;

class ServiceTest : public ::testing::Test {
 protected:
  // PRIMESH_SERVICE_LOGS=1 shows the server's log lines.
  void SetUp() override { server::SetLogEnabled(std::getenv("PRIMESH_SERVICE_LOGS") != nullptr); }

  void StartServer(server::ServerOptions options = {}) {
    options.listen = "127.0.0.1:0";
    options.data_dir = dir_.path() + "/data";
    options.jobs.threads_per_job = 1;
    absl::StatusOr<std::unique_ptr<server::Server>> s = server::Server::Start(options);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    stub_ = Connect(server_->address());
  }

  std::string Upload(const std::string& bytes) {
    v1::Upload upload;
    grpc::Status s = UploadAll(*stub_, bytes, upload);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(upload.state(), v1::Upload::COMPLETE);
    return upload.name();
  }

  TempDir dir_;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<v1::Reconstruction::Stub> stub_;
};

TEST_F(ServiceTest, FullFlowProducesTheArtifactsOfReconstruct) {
  StartServer();
  const std::string upload = Upload(BoxScanText(3000, 4));
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, upload, job).ok());
  EXPECT_THAT(job.name(), ::testing::StartsWith("jobs/"));
  EXPECT_EQ(job.state(), v1::Job::QUEUED);

  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots).ok());
  ASSERT_FALSE(snapshots.empty());
  const v1::Job& done = snapshots.back();
  ASSERT_EQ(done.state(), v1::Job::SUCCEEDED) << done.error().message();
  EXPECT_EQ(done.attempt(), 1);
  EXPECT_TRUE(done.has_start_time() && done.has_end_time());
  EXPECT_EQ(done.result().points(), 3000);
  EXPECT_GE(done.result().primitives(), 1);
  EXPECT_DOUBLE_EQ(done.progress().fraction(), 1.0);
  for (size_t i = 1; i < snapshots.size(); ++i) {
    EXPECT_GE(snapshots[i].progress().fraction(), snapshots[i - 1].progress().fraction());
  }

  // Every artifact the job lists is served, byte-exact against its recorded sha256.
  std::set<v1::ArtifactKind> kinds;
  for (const v1::Artifact& a : done.result().artifacts()) {
    kinds.insert(a.kind());
    std::string bytes;
    ASSERT_TRUE(ReadWholeArtifact(*stub_, job.name(), a.kind(), bytes).ok()) << a.file_name();
    EXPECT_EQ(static_cast<int64_t>(bytes.size()), a.size_bytes());
    EXPECT_EQ(server::Sha256Hex(bytes), a.sha256());
    // Resuming a download from an offset gives the tail.
    std::string tail;
    ASSERT_TRUE(ReadWholeArtifact(*stub_, job.name(), a.kind(), tail, a.size_bytes() / 2).ok());
    EXPECT_EQ(tail, bytes.substr(a.size_bytes() / 2));
  }
  EXPECT_TRUE(kinds.contains(v1::LABELS) && kinds.contains(v1::PRIMITIVES) &&
              kinds.contains(v1::REPORT) && kinds.contains(v1::CURVES));
  // The mesh in the default formats of `reconstruct`: Draco, GLB and PLY.
  EXPECT_TRUE(kinds.contains(v1::MESH_DRACO) && kinds.contains(v1::MESH_GLB) &&
              kinds.contains(v1::MESH_PLY));

  v1::GetJobResultRequest result_request;
  result_request.set_name(job.name());
  v1::JobResultView view;
  ASSERT_TRUE(stub_->GetJobResult(Context().get(), result_request, &view).ok());
  EXPECT_EQ(view.name(), job.name() + "/result");
  EXPECT_EQ(view.summary().points(), 3000);
  // The boundary curves inline, consistent with the summary and with themselves.
  const v1::Curves& curves = view.curves();
  EXPECT_GT(view.summary().curves(), 0);
  ASSERT_EQ(curves.curve_offsets_size(), view.summary().curves() + 1);
  const uint32_t points = curves.curve_offsets(curves.curve_offsets_size() - 1);
  EXPECT_GT(points, 0u);
  EXPECT_EQ(curves.positions_size(), static_cast<int>(3 * points));
  EXPECT_EQ(curves.point_kinds_size(), static_cast<int>(points));
  EXPECT_EQ(curves.adjacent_offsets_size(), static_cast<int>(points + 1));
  EXPECT_EQ(curves.primitive_ids_size(), view.summary().curves());
  EXPECT_EQ(curves.outer_size(), view.summary().curves());
  for (int id : curves.primitive_ids()) {
    EXPECT_TRUE(id >= 0 && id < view.summary().primitives()) << id;
  }

  v1::ListJobsRequest list;
  v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(Context().get(), list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 1);
  EXPECT_EQ(listed.jobs(0).name(), job.name());

  v1::DeleteJobRequest del;
  del.set_name(job.name());
  google::protobuf::Empty empty;
  ASSERT_TRUE(stub_->DeleteJob(Context().get(), del, &empty).ok());
  v1::GetJobRequest get;
  get.set_name(job.name());
  v1::Job gone;
  EXPECT_EQ(stub_->GetJob(Context().get(), get, &gone).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServiceTest, InterruptedUploadResumesFromTheCommittedSize) {
  StartServer();
  const std::string bytes = BoxScanText(2000, 4, 3 << 20);
  v1::StartUploadRequest start;
  start.set_size_bytes(static_cast<int64_t>(bytes.size()));
  start.set_sha256(server::Sha256Hex(bytes));
  start.set_file_name("box.xyz");
  v1::Upload upload;
  ASSERT_TRUE(stub_->StartUpload(Context().get(), start, &upload).ok());
  const int64_t chunk = upload.chunk_size();
  ASSERT_EQ(chunk, 1 << 20);
  {
    // Two chunks, then the client goes away mid-stream.
    auto context = Context();
    v1::Upload reply;
    auto writer = stub_->WriteUpload(context.get(), &reply);
    for (int i = 0; i < 2; ++i) {
      v1::WriteUploadRequest request;
      request.set_name(upload.name());
      request.set_write_offset(i * chunk);
      request.set_data(bytes.substr(i * chunk, chunk));
      request.set_crc32c(server::Crc32c(request.data()));
      ASSERT_TRUE(writer->Write(request));
    }
    // Let the server store what it received, then break the stream.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    context->TryCancel();
    writer->Finish();
  }
  v1::QueryUploadRequest query;
  query.set_name(upload.name());
  v1::Upload current;
  ASSERT_TRUE(stub_->QueryUpload(Context().get(), query, &current).ok());
  EXPECT_EQ(current.state(), v1::Upload::ACTIVE);
  EXPECT_EQ(current.committed_size() % chunk, 0);
  EXPECT_GT(current.committed_size(), 0);
  // The rest, chunk by chunk through the unary call that browsers use.
  for (int64_t offset = current.committed_size(); offset < static_cast<int64_t>(bytes.size());
       offset += chunk) {
    v1::WriteUploadChunkRequest request;
    request.set_name(upload.name());
    request.set_write_offset(offset);
    request.set_data(bytes.substr(offset, chunk));
    request.set_crc32c(server::Crc32c(request.data()));
    ASSERT_TRUE(stub_->WriteUploadChunk(Context().get(), request, &current).ok());
  }
  EXPECT_EQ(current.state(), v1::Upload::COMPLETE);
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, upload.name(), job).ok());
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::SUCCEEDED) << snapshots.back().error().message();
  EXPECT_EQ(snapshots.back().result().points(), 2000);
}

TEST_F(ServiceTest, CorruptChunkWrongOffsetAndWrongSha256AreRejected) {
  StartServer();
  const std::string bytes = BoxScanText(500, 4);
  v1::StartUploadRequest start;
  start.set_size_bytes(static_cast<int64_t>(bytes.size()));
  start.set_sha256(server::Sha256Hex(bytes + "x"));  // not these bytes' hash
  v1::Upload upload;
  ASSERT_TRUE(stub_->StartUpload(Context().get(), start, &upload).ok());

  v1::WriteUploadChunkRequest request;
  request.set_name(upload.name());
  request.set_write_offset(0);
  request.set_data(bytes);
  request.set_crc32c(server::Crc32c(bytes) ^ 1);
  v1::Upload reply;
  grpc::Status corrupt = stub_->WriteUploadChunk(Context().get(), request, &reply);
  EXPECT_EQ(corrupt.error_code(), grpc::StatusCode::DATA_LOSS);
  EXPECT_THAT(corrupt.error_message(), HasSubstr("crc32c"));

  request.set_write_offset(7);
  request.set_crc32c(server::Crc32c(bytes));
  grpc::Status offset = stub_->WriteUploadChunk(Context().get(), request, &reply);
  EXPECT_EQ(offset.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(offset.error_message(), HasSubstr("write_offset"));
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(offset.error_details()));
  ASSERT_EQ(details.details_size(), 1);
  v1::UploadOffsetMismatch mismatch;
  ASSERT_TRUE(details.details(0).UnpackTo(&mismatch));
  EXPECT_EQ(mismatch.committed_size(), 0);

  request.set_write_offset(0);
  grpc::Status sha = stub_->WriteUploadChunk(Context().get(), request, &reply);
  EXPECT_EQ(sha.error_code(), grpc::StatusCode::DATA_LOSS);
  EXPECT_THAT(sha.error_message(), HasSubstr("sha256"));
  v1::QueryUploadRequest query;
  query.set_name(upload.name());
  ASSERT_TRUE(stub_->QueryUpload(Context().get(), query, &reply).ok());
  EXPECT_EQ(reply.committed_size(), 0);
  EXPECT_EQ(reply.state(), v1::Upload::ACTIVE);
}

TEST_F(ServiceTest, CreateJobAndStartUploadAreIdempotentPerRequestId) {
  StartServer();
  const std::string bytes = BoxScanText(500, 4);
  v1::StartUploadRequest start;
  start.set_size_bytes(static_cast<int64_t>(bytes.size()));
  start.set_sha256(server::Sha256Hex(bytes));
  start.set_request_id("upload-1");
  v1::Upload first, second;
  ASSERT_TRUE(stub_->StartUpload(Context().get(), start, &first).ok());
  ASSERT_TRUE(stub_->StartUpload(Context().get(), start, &second).ok());
  EXPECT_EQ(first.name(), second.name());
  v1::Upload done;
  ASSERT_TRUE(UploadAll(*stub_, bytes, done).ok());

  v1::Job a, b;
  ASSERT_TRUE(Create(*stub_, done.name(), a, "job-request-1").ok());
  ASSERT_TRUE(Create(*stub_, done.name(), b, "job-request-1").ok());
  EXPECT_EQ(a.name(), b.name());
  v1::ListJobsResponse listed;
  ASSERT_TRUE(stub_->ListJobs(Context().get(), v1::ListJobsRequest(), &listed).ok());
  EXPECT_EQ(listed.jobs_size(), 1);
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, a.name(), snapshots).ok());
}

TEST_F(ServiceTest, CancelWhileRunningEndsCancelledAndKeepsTheJob) {
  server::ServerOptions options;
  options.jobs.test_job_delay = absl::Seconds(20);
  StartServer(options);
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, Upload(BoxScanText(500, 4)), job).ok());
  ASSERT_TRUE(WaitForState(*stub_, job.name(), v1::Job::RUNNING));
  v1::CancelJobRequest cancel;
  cancel.set_name(job.name());
  v1::Job reply;
  ASSERT_TRUE(stub_->CancelJob(Context().get(), cancel, &reply).ok());
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots, std::chrono::seconds(10)).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::CANCELLED);
  EXPECT_EQ(snapshots.back().error().code(), static_cast<int>(grpc::StatusCode::CANCELLED));
  v1::GetJobRequest get;
  get.set_name(job.name());
  ASSERT_TRUE(stub_->GetJob(Context().get(), get, &reply).ok());
  EXPECT_EQ(reply.state(), v1::Job::CANCELLED);
}

TEST_F(ServiceTest, AJobBeyondTheTimeoutFailsWithDeadlineExceeded) {
  server::ServerOptions options;
  options.jobs.job_timeout = absl::Milliseconds(300);
  options.jobs.test_job_delay = absl::Seconds(20);
  StartServer(options);
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, Upload(BoxScanText(300, 4)), job).ok());
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots, std::chrono::seconds(10)).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::FAILED);
  EXPECT_EQ(snapshots.back().error().code(), static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED));
}

TEST_F(ServiceTest, ACloudBeyondThePointLimitFailsTheJob) {
  server::ServerOptions options;
  options.jobs.max_points = 100;
  StartServer(options);
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, Upload(BoxScanText(300, 4)), job).ok());
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots, std::chrono::seconds(20)).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::FAILED);
  EXPECT_EQ(snapshots.back().error().code(),
            static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
  EXPECT_THAT(snapshots.back().error().message(), HasSubstr("input"));
}

TEST_F(ServiceTest, AFullQueueIsResourceExhausted) {
  server::ServerOptions options;
  options.jobs.workers = 1;
  options.jobs.max_queued = 2;
  options.jobs.test_job_delay = absl::Seconds(20);
  StartServer(options);
  const std::string upload = Upload(BoxScanText(500, 4));
  std::vector<std::string> created;
  int exhausted = 0;
  for (int i = 0; i < 8; ++i) {
    v1::Job job;
    grpc::Status s = Create(*stub_, upload, job);
    if (s.ok()) {
      created.push_back(job.name());
      // The first one leaves the queue for the worker; wait for that, so the count is exact.
      if (created.size() == 1) {
        ASSERT_TRUE(WaitForState(*stub_, job.name(), v1::Job::RUNNING));
      }
    } else {
      EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
      EXPECT_THAT(s.error_message(), HasSubstr("queue is full"));
      ++exhausted;
    }
  }
  EXPECT_EQ(created.size(), 3u);  // one running, two queued
  EXPECT_EQ(exhausted, 5);
  for (const std::string& name : created) {
    v1::CancelJobRequest cancel;
    cancel.set_name(name);
    v1::Job reply;
    EXPECT_TRUE(stub_->CancelJob(Context().get(), cancel, &reply).ok());
  }
  for (const std::string& name : created) {
    EXPECT_TRUE(WaitForState(*stub_, name, v1::Job::CANCELLED));
  }
}

TEST_F(ServiceTest, BadRequestsGetTheRightCodeAndNameTheField) {
  server::ServerOptions options;
  options.jobs.max_upload_bytes = 1 << 20;
  StartServer(options);
  struct Case {
    std::string what;
    grpc::Status status;
    grpc::StatusCode code;
    std::string field;
  };
  std::vector<Case> cases;
  auto start = [&](int64_t size, std::string sha) {
    v1::StartUploadRequest r;
    r.set_size_bytes(size);
    r.set_sha256(sha);
    v1::Upload u;
    return stub_->StartUpload(Context().get(), r, &u);
  };
  const std::string good_sha(64, 'a');
  cases.push_back({"size 0", start(0, good_sha), grpc::StatusCode::INVALID_ARGUMENT, "size_bytes"});
  cases.push_back(
      {"too big", start(2 << 20, good_sha), grpc::StatusCode::RESOURCE_EXHAUSTED, "size_bytes"});
  cases.push_back({"bad sha", start(10, "xyz"), grpc::StatusCode::INVALID_ARGUMENT, "sha256"});

  v1::Upload active;
  {
    v1::StartUploadRequest r;
    r.set_size_bytes(10);
    r.set_sha256(good_sha);
    ASSERT_TRUE(stub_->StartUpload(Context().get(), r, &active).ok());
  }
  {
    v1::WriteUploadChunkRequest r;
    r.set_name(active.name());
    r.set_data(std::string(11, 'x'));
    v1::Upload u;
    cases.push_back({"beyond size", stub_->WriteUploadChunk(Context().get(), r, &u),
                     grpc::StatusCode::INVALID_ARGUMENT, "data"});
    r.set_name("uploads/");
    cases.push_back({"bad upload name", stub_->WriteUploadChunk(Context().get(), r, &u),
                     grpc::StatusCode::INVALID_ARGUMENT, "name"});
    r.set_name("uploads/doesnotexist");
    cases.push_back({"unknown upload", stub_->WriteUploadChunk(Context().get(), r, &u),
                     grpc::StatusCode::NOT_FOUND, "uploads/doesnotexist"});
  }
  {
    v1::CreateJobRequest r;
    v1::Job j;
    r.set_upload("nope");
    cases.push_back({"bad upload", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "upload"});
    r.set_upload(active.name());
    cases.push_back({"incomplete upload", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::FAILED_PRECONDITION, "upload"});
    r.mutable_options()->mutable_estimate()->set_growth(0.5);
    cases.push_back({"bad growth", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "growth"});
    r.mutable_options()->mutable_estimate()->clear_growth();
    r.mutable_options()->mutable_estimate()->add_viewpoint(1.0);
    cases.push_back({"bad viewpoint", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "viewpoint"});
    r.mutable_options()->Clear();
    r.mutable_options()->mutable_detect()->set_probability(2.0);
    cases.push_back({"bad probability", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "probability"});
    r.mutable_options()->Clear();
    r.mutable_options()->set_threads(-1);
    cases.push_back({"bad threads", stub_->CreateJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "threads"});
  }
  {
    v1::GetJobRequest r;
    v1::Job j;
    r.set_name("jobs/../../etc");
    cases.push_back({"bad job name", stub_->GetJob(Context().get(), r, &j),
                     grpc::StatusCode::INVALID_ARGUMENT, "name"});
    r.set_name("jobs/0123456789abcdef");
    cases.push_back({"unknown job", stub_->GetJob(Context().get(), r, &j),
                     grpc::StatusCode::NOT_FOUND, "jobs/0123456789abcdef"});
  }
  {
    v1::ListJobsRequest r;
    v1::ListJobsResponse l;
    r.set_filter("state = DONE");
    cases.push_back({"bad filter", stub_->ListJobs(Context().get(), r, &l),
                     grpc::StatusCode::INVALID_ARGUMENT, "filter"});
    r.Clear();
    r.set_page_token("garbage");
    cases.push_back({"bad token", stub_->ListJobs(Context().get(), r, &l),
                     grpc::StatusCode::INVALID_ARGUMENT, "page_token"});
    r.Clear();
    r.set_page_size(-3);
    cases.push_back({"bad page size", stub_->ListJobs(Context().get(), r, &l),
                     grpc::StatusCode::INVALID_ARGUMENT, "page_size"});
  }
  {
    std::string bytes;
    cases.push_back(
        {"no kind",
         ReadWholeArtifact(*stub_, "jobs/0123456789abcdef", v1::ARTIFACT_KIND_UNSPECIFIED, bytes),
         grpc::StatusCode::INVALID_ARGUMENT, "kind"});
    cases.push_back({"bad offset",
                     ReadWholeArtifact(*stub_, "jobs/0123456789abcdef", v1::REPORT, bytes, -1),
                     grpc::StatusCode::INVALID_ARGUMENT, "read_offset"});
  }
  {
    v1::WatchJobRequest r;
    r.set_name("nope");
    auto context = Context();
    auto reader = stub_->WatchJob(context.get(), r);
    v1::Job j;
    while (reader->Read(&j)) {
    }
    cases.push_back({"bad watch", reader->Finish(), grpc::StatusCode::INVALID_ARGUMENT, "name"});
  }
  for (const Case& c : cases) {
    EXPECT_EQ(c.status.error_code(), c.code) << c.what << ": " << c.status.error_message();
    EXPECT_THAT(c.status.error_message(), HasSubstr(c.field)) << c.what;
  }
}

TEST_F(ServiceTest, ListJobsPagesAndFilters) {
  StartServer();
  const std::string upload = Upload(BoxScanText(400, 4));
  std::vector<std::string> names;
  for (int i = 0; i < 5; ++i) {
    v1::Job job;
    ASSERT_TRUE(Create(*stub_, upload, job).ok());
    names.push_back(job.name());
  }
  for (const std::string& name : names) {
    ASSERT_TRUE(WaitForState(*stub_, name, v1::Job::SUCCEEDED, std::chrono::seconds(60)));
  }
  std::vector<std::string> seen;
  v1::ListJobsRequest request;
  request.set_page_size(2);
  request.set_filter("state = SUCCEEDED OR state = FAILED");
  int pages = 0;
  for (;;) {
    v1::ListJobsResponse response;
    ASSERT_TRUE(stub_->ListJobs(Context().get(), request, &response).ok());
    ++pages;
    for (const v1::Job& j : response.jobs()) seen.push_back(j.name());
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  EXPECT_EQ(pages, 3);
  std::reverse(names.begin(), names.end());  // newest first
  EXPECT_EQ(seen, names);
  request.Clear();
  request.set_filter("state = RUNNING");
  v1::ListJobsResponse running;
  ASSERT_TRUE(stub_->ListJobs(Context().get(), request, &running).ok());
  EXPECT_EQ(running.jobs_size(), 0);
}

TEST_F(ServiceTest, MissingOrWrongTokenIsUnauthenticated) {
  server::ServerOptions options;
  options.auth_token = "s3cret";
  StartServer(options);
  v1::ListJobsResponse response;
  EXPECT_EQ(stub_->ListJobs(Context().get(), v1::ListJobsRequest(), &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(stub_->ListJobs(Context("wrong").get(), v1::ListJobsRequest(), &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(stub_->ListJobs(Context("s3cret").get(), v1::ListJobsRequest(), &response).ok());
  v1::Upload upload;
  EXPECT_EQ(UploadAll(*stub_, "1 2 3\n", upload).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(UploadAll(*stub_, BoxScanText(300, 4), upload, "s3cret").ok());
}

TEST_F(ServiceTest, TlsServesWithTheGivenCertificate) {
  const std::string key = dir_.path() + "/key.pem", cert = dir_.path() + "/cert.pem";
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=DNS:localhost -keyout " +
      key + " -out " + cert + " >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) GTEST_SKIP() << "no openssl to make a certificate";
  server::ServerOptions options;
  options.tls_cert_pem = ReadFileBytes(cert);
  options.tls_key_pem = ReadFileBytes(key);
  StartServer(options);
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = ReadFileBytes(cert);
  grpc::ChannelArguments args;
  args.SetSslTargetNameOverride("localhost");
  auto secure = v1::Reconstruction::NewStub(
      grpc::CreateCustomChannel(server_->address(), grpc::SslCredentials(ssl), args));
  v1::ListJobsResponse listed;
  EXPECT_TRUE(secure->ListJobs(Context().get(), v1::ListJobsRequest(), &listed).ok());
  // A plaintext client does not get through.
  EXPECT_FALSE(
      stub_->ListJobs(Context("", std::chrono::seconds(2)).get(), v1::ListJobsRequest(), &listed)
          .ok());
}

TEST_F(ServiceTest, GracefulShutdownRequeuesTheRunningJobAndARestartRunsIt) {
  server::ServerOptions options;
  options.jobs.test_job_delay = absl::Seconds(1);
  StartServer(options);
  v1::Job job;
  ASSERT_TRUE(Create(*stub_, Upload(BoxScanText(1000, 4)), job).ok());
  ASSERT_TRUE(WaitForState(*stub_, job.name(), v1::Job::RUNNING));
  server_->Shutdown();
  server_.reset();
  StartServer();  // same data dir, no delay
  std::vector<v1::Job> snapshots;
  ASSERT_TRUE(WatchToEnd(*stub_, job.name(), snapshots).ok());
  EXPECT_EQ(snapshots.back().state(), v1::Job::SUCCEEDED) << snapshots.back().error().message();
  EXPECT_EQ(snapshots.back().attempt(), 1);  // a graceful stop does not use up an attempt
}

}  // namespace
}  // namespace primesh::testing_service
