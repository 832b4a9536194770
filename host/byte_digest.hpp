#pragma once
// FNV-1a, 64 bits, over bytes: the names of cache files (a scene key's),
// the settled bed's position digest, and the digest every chunked HDF5
// dataset carries beside HDF5's Fletcher32 (host/hdf5_file.hpp), which
// cannot see a run of zero bytes turned to 0xFF (a 16-bit word 0x0000 and
// 0xFFFF are the same modulo 65535: what an erased flash page reads as).
#include <cstddef>
#include <cstdint>
#include <string>

namespace mixstress {

inline std::uint64_t fnv1a(const void* data, std::size_t bytes) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = 0; k < bytes; ++k) {
    h ^= p[k];
    h *= 1099511628211ULL;
  }
  return h;
}
inline std::uint64_t fnv1a(const std::string& s) { return fnv1a(s.data(), s.size()); }

}  // namespace mixstress
