#include "server/server.h"

#include <chrono>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"
#include "server/file_blob_store.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/reconstruction_service.h"
#include "server/sqlite_job_store.h"

namespace primesh::server {

struct Server::Impl {
  Metrics metrics;
  std::unique_ptr<JobManager> manager;
  std::unique_ptr<ReconstructionService> service;
  std::unique_ptr<grpc::Server> grpc_server;
  std::string address;
  int port = 0;
  bool shut_down = false;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() {
  Shutdown();
  // The gRPC server goes before the manager whose pools its last calls may still use.
  impl_->grpc_server.reset();
  impl_->service.reset();
  impl_->manager.reset();
}

const std::string& Server::address() const { return impl_->address; }
int Server::port() const { return impl_->port; }

absl::StatusOr<std::unique_ptr<Server>> Server::Start(const ServerOptions& options) {
  if (options.data_dir.empty()) return absl::InvalidArgumentError("--data-dir: required");
  if (options.tls_cert_pem.empty() != options.tls_key_pem.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
  }
  std::error_code error;
  std::filesystem::create_directories(options.data_dir, error);
  if (error) {
    return absl::UnavailableError(
        absl::StrCat("--data-dir ", options.data_dir, ": ", error.message()));
  }
  auto impl = std::make_unique<Impl>();
  if (!options.metrics_listen.empty()) {
    if (absl::Status s = impl->metrics.Serve(options.metrics_listen); !s.ok()) return s;
  }
  absl::StatusOr<std::unique_ptr<SqliteJobStore>> jobs =
      SqliteJobStore::Open(options.data_dir + "/primesh.db");
  if (!jobs.ok()) return jobs.status();
  absl::StatusOr<std::unique_ptr<FileBlobStore>> blobs =
      FileBlobStore::Open(options.data_dir + "/blobs");
  if (!blobs.ok()) return blobs.status();
  absl::StatusOr<std::unique_ptr<JobManager>> manager =
      JobManager::Create(options.jobs, *std::move(jobs), *std::move(blobs), &impl->metrics);
  if (!manager.ok()) return manager.status();
  impl->manager = *std::move(manager);
  impl->service = std::make_unique<ReconstructionService>(impl->manager.get(), &impl->metrics,
                                                          options.auth_token);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> credentials;
  if (!options.tls_cert_pem.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({options.tls_key_pem, options.tls_cert_pem});
    credentials = grpc::SslServerCredentials(ssl);
  } else {
    credentials = grpc::InsecureServerCredentials();
  }
  builder.AddListeningPort(options.listen, credentials, &impl->port);
  builder.RegisterService(impl->service.get());
  // 1 MiB chunks plus framing, with room for clients that send a little more.
  builder.SetMaxReceiveMessageSize(8 << 20);
  impl->grpc_server = builder.BuildAndStart();
  if (impl->grpc_server == nullptr || impl->port == 0) {
    return absl::UnavailableError(absl::StrCat("--listen ", options.listen, ": cannot listen"));
  }
  const size_t colon = options.listen.rfind(':');
  impl->address = absl::StrCat(options.listen.substr(0, colon), ":", impl->port);
  impl->grpc_server->GetHealthCheckService()->SetServingStatus(true);
  impl->grpc_server->GetHealthCheckService()->SetServingStatus(
      std::string(v1::Reconstruction::service_full_name()), true);
  LogEvent({{"event", "start"},
            {"address", impl->address},
            {"data_dir", options.data_dir},
            {"workers", absl::StrCat(options.jobs.workers)},
            {"max_queued", absl::StrCat(options.jobs.max_queued)},
            {"auth", options.auth_token.empty() ? "none" : "bearer"},
            {"tls", options.tls_cert_pem.empty() ? "off" : "on"}});
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

void Server::Shutdown() {
  if (impl_->shut_down) return;
  impl_->shut_down = true;
  LogEvent({{"event", "shutdown"}, {"address", impl_->address}});
  impl_->grpc_server->GetHealthCheckService()->SetServingStatus(false);
  impl_->manager->Shutdown();
  // Unary calls finish; watch and download streams are cut after the grace period.
  impl_->grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  LogEvent({{"event", "stopped"}, {"address", impl_->address}});
}

}  // namespace primesh::server
