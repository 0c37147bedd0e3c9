// The primesh server assembled: the stores in the data directory, the JobManager, the gRPC
// service with health checking and reflection, and the metrics endpoint. main.cc runs one; the
// integration tests run one in-process.
//
//   ServerOptions options;
//   options.listen = "127.0.0.1:0";
//   options.data_dir = dir;
//   PRIMESH_ASSIGN_OR_RETURN(std::unique_ptr<Server> server, Server::Start(options));
//   Connect(server->address());
//   server->Shutdown();
#ifndef PRIMESH_SERVER_SERVER_H_
#define PRIMESH_SERVER_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/job_manager.h"

namespace primesh::server {

struct ServerOptions {
  // HOST:PORT; port 0 picks a free one (see Server::address()).
  std::string listen = "127.0.0.1:50051";
  // The database (primesh.db) and the blobs live here; created when absent.
  std::string data_dir;
  // When not empty, every call but the health service needs `authorization: Bearer <token>`.
  std::string auth_token;
  // PEM; both or neither. Neither = plaintext (for loopback and behind a TLS-terminating proxy).
  std::string tls_cert_pem;
  std::string tls_key_pem;
  // HOST:PORT of the Prometheus /metrics endpoint; empty = none.
  std::string metrics_listen;
  JobManagerOptions jobs;
};

class Server {
 public:
  static absl::StatusOr<std::unique_ptr<Server>> Start(const ServerOptions& options);
  // Shuts down if that has not happened.
  ~Server();

  // "HOST:PORT" with the port actually bound.
  const std::string& address() const;
  int port() const;

  // Graceful: reports NOT_SERVING, stops the workers (running jobs go back to the queue for the
  // next start), finishes the calls in flight (streams are cut after a short grace period).
  // Idempotent.
  void Shutdown();

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_SERVER_H_
