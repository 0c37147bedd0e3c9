// SHA-256 (FIPS 180-4) over OpenSSL's libcrypto, which gRPC already links: the digest every
// upload and artifact is verified against, as 64 lowercase hex digits.
//
//   Sha256 hash;
//   hash.Update(part1);
//   hash.Update(part2);
//   std::string hex = hash.HexDigest();
#ifndef PRIMESH_SERVER_SHA256_H_
#define PRIMESH_SERVER_SHA256_H_

#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace primesh::server {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::string_view bytes);
  // The digest of everything updated so far, 64 lowercase hex digits; ends the hash.
  std::string HexDigest();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

std::string Sha256Hex(std::string_view bytes);

// The SHA-256 of the file at `path`, read in 1 MiB blocks. kNotFound / kUnavailable with the path.
absl::StatusOr<std::string> Sha256File(const std::string& path);

// True for 64 hex digits (either case).
bool IsSha256Hex(std::string_view s);

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_SHA256_H_
