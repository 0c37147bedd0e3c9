#include "tests/integration/service_env.h"

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "server/crc32c.h"
#include "server/sha256.h"

namespace primesh::testing_service {

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base != nullptr ? base : "/tmp") + "/primesh-svc-XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) std::abort();
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code error;
  std::filesystem::remove_all(path_, error);
}

std::string BoxScanText(int points, uint64_t seed, size_t min_bytes) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double size[3] = {1.0, 0.8, 0.6};
  const double area[3] = {size[1] * size[2], size[0] * size[2], size[0] * size[1]};
  const double total = 2 * (area[0] + area[1] + area[2]);
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(6);
  for (int i = 0; i < points; ++i) {
    // A face with probability proportional to its area, then a uniform point on it.
    double r = unit(random) * total;
    int axis = 0;
    while (axis < 2 && r > 2 * area[axis]) r -= 2 * area[axis++];
    const bool high = r > area[axis];
    double p[3];
    for (int k = 0; k < 3; ++k) p[k] = unit(random) * size[k];
    p[axis] = high ? size[axis] : 0.0;
    out << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  std::string text = out.str();
  const std::string pad =
      "# padding so that the upload spans several chunks " + std::string(60, '.') + "\n";
  while (text.size() < min_bytes) text += pad;
  return text;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::unique_ptr<v1::Reconstruction::Stub> Connect(const std::string& address) {
  return v1::Reconstruction::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
}

std::unique_ptr<grpc::ClientContext> Context(const std::string& token,
                                             std::chrono::milliseconds timeout) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
  return context;
}

grpc::Status UploadAll(v1::Reconstruction::Stub& stub, const std::string& bytes, v1::Upload& upload,
                       const std::string& token) {
  v1::StartUploadRequest start;
  start.set_size_bytes(static_cast<int64_t>(bytes.size()));
  start.set_sha256(server::Sha256Hex(bytes));
  start.set_file_name("box.xyz");
  if (grpc::Status s = stub.StartUpload(Context(token).get(), start, &upload); !s.ok()) return s;
  auto context = Context(token);
  v1::Upload reply;
  auto writer = stub.WriteUpload(context.get(), &reply);
  const size_t chunk = static_cast<size_t>(upload.chunk_size());
  for (size_t offset = 0; offset < bytes.size(); offset += chunk) {
    v1::WriteUploadRequest request;
    request.set_name(upload.name());
    request.set_write_offset(static_cast<int64_t>(offset));
    request.set_data(bytes.substr(offset, chunk));
    request.set_crc32c(server::Crc32c(request.data()));
    if (!writer->Write(request)) break;
  }
  writer->WritesDone();
  grpc::Status status = writer->Finish();
  if (status.ok()) upload = reply;
  return status;
}

grpc::Status Create(v1::Reconstruction::Stub& stub, const std::string& upload, v1::Job& job,
                    const std::string& request_id, const std::string& token) {
  v1::CreateJobRequest request;
  request.set_upload(upload);
  request.set_request_id(request_id);
  request.mutable_options()->set_threads(1);
  return stub.CreateJob(Context(token).get(), request, &job);
}

grpc::Status WatchToEnd(v1::Reconstruction::Stub& stub, const std::string& job,
                        std::vector<v1::Job>& snapshots, std::chrono::milliseconds timeout) {
  auto context = Context("", timeout);
  v1::WatchJobRequest request;
  request.set_name(job);
  auto reader = stub.WatchJob(context.get(), request);
  v1::Job snapshot;
  while (reader->Read(&snapshot)) snapshots.push_back(snapshot);
  return reader->Finish();
}

bool WaitForState(v1::Reconstruction::Stub& stub, const std::string& job, v1::Job::State state,
                  std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    v1::GetJobRequest request;
    request.set_name(job);
    v1::Job current;
    if (stub.GetJob(Context("", std::chrono::seconds(5)).get(), request, &current).ok() &&
        current.state() == state) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

grpc::Status ReadWholeArtifact(v1::Reconstruction::Stub& stub, const std::string& job,
                               v1::ArtifactKind kind, std::string& bytes, int64_t offset) {
  auto context = Context();
  v1::ReadArtifactRequest request;
  request.set_job(job);
  request.set_kind(kind);
  request.set_read_offset(offset);
  auto reader = stub.ReadArtifact(context.get(), request);
  v1::ArtifactChunk chunk;
  while (reader->Read(&chunk)) {
    if (server::Crc32c(chunk.data()) != chunk.crc32c()) {
      return grpc::Status(grpc::StatusCode::DATA_LOSS, "chunk crc32c mismatch");
    }
    bytes += chunk.data();
  }
  return reader->Finish();
}

}  // namespace primesh::testing_service
