// Internal to io: bounds-checked reading of binary bodies (PLY; usable for PCD and LAS too).
// Loads copy bytes (no alignment or aliasing assumption) and convert from the file's byte order;
// a read past the end fails instead of touching memory beyond the input.
//
//   ByteCursor cursor(bytes, header_size);
//   uint32_t count;
//   if (!cursor.Read(count, std::endian::little)) return Truncated(cursor.offset());
//   const char* rows = cursor.Take(count * row_size);  // nullptr when fewer bytes remain
#ifndef PRIMESH_IO_BYTE_CURSOR_H_
#define PRIMESH_IO_BYTE_CURSOR_H_

#include <array>
#include <bit>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <type_traits>

namespace primesh::io::internal {

// `value` with its bytes in reverse order (std::byteswap is C++23), floats included.
template <typename T>
T ByteSwap(T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::array<char, sizeof(T)> bytes;
  std::memcpy(bytes.data(), &value, sizeof(T));
  for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  std::memcpy(&value, bytes.data(), sizeof(T));
  return value;
}

// The T stored at `p` in byte order `order`. The caller guarantees sizeof(T) readable bytes.
template <typename T>
T LoadScalar(const char* p, std::endian order) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  if constexpr (sizeof(T) > 1) {
    if (order != std::endian::native) value = ByteSwap(value);
  }
  return value;
}

class ByteCursor {
 public:
  explicit ByteCursor(std::string_view bytes, size_t offset = 0)
      : bytes_(bytes), offset_(offset < bytes.size() ? offset : bytes.size()) {}

  size_t offset() const { return offset_; }
  size_t remaining() const { return bytes_.size() - offset_; }

  // The next `n` bytes, moving past them; nullptr (and no move) when fewer remain.
  const char* Take(size_t n) {
    if (n > remaining()) return nullptr;
    const char* p = bytes_.data() + offset_;
    offset_ += n;
    return p;
  }

  // Moves past `n` bytes; false (and no move) when fewer remain.
  bool Skip(size_t n) { return Take(n) != nullptr; }

  // Reads one T stored in byte order `order`; false (and no move) when too few bytes remain.
  template <typename T>
  bool Read(T& out, std::endian order) {
    const char* p = Take(sizeof(T));
    if (p == nullptr) return false;
    out = LoadScalar<T>(p, order);
    return true;
  }

 private:
  std::string_view bytes_;
  size_t offset_;
};

}  // namespace primesh::io::internal

#endif  // PRIMESH_IO_BYTE_CURSOR_H_
