// CRC-32C (Castagnoli, polynomial 0x1EDC6F41, reflected 0x82F63B78), the checksum of every upload
// and artifact chunk, as gRPC, GCS and iSCSI (RFC 3720) compute it.
//
//   uint32_t crc = Crc32c(chunk);                 // one piece
//   uint32_t whole = Crc32cExtend(Crc32c(a), b);  // a then b
#ifndef PRIMESH_SERVER_CRC32C_H_
#define PRIMESH_SERVER_CRC32C_H_

#include <cstdint>
#include <string_view>

namespace primesh::server {

// The CRC-32C of `bytes` continued from `crc` (the CRC of what came before; 0 for nothing).
uint32_t Crc32cExtend(uint32_t crc, std::string_view bytes);

inline uint32_t Crc32c(std::string_view bytes) { return Crc32cExtend(0, bytes); }

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_CRC32C_H_
