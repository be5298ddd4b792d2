// Exact bytes of numbers and strings, for records exchanged between MPI
// ranks and kept in checkpoints: integers and doubles as their 8 bytes
// (doubles bit for bit), strings behind their length. Read back in the order
// written, on the same machine.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace tra {

inline void PutU64(std::string& bytes, std::uint64_t v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); }
inline void PutF64(std::string& bytes, double v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); }
inline void PutString(std::string& bytes, const std::string& s) {
  PutU64(bytes, s.size());
  bytes += s;
}

/// The 8 bytes at `at`, moving `at` past them.
/// @throws std::runtime_error "truncated record" if the bytes end early.
inline std::uint64_t GetU64(const std::string& bytes, size_t& at) {
  if (at + 8 > bytes.size()) throw std::runtime_error("truncated record");
  std::uint64_t v;
  std::memcpy(&v, bytes.data() + at, 8);
  at += 8;
  return v;
}
/// @throws std::runtime_error "truncated record" if the bytes end early.
inline double GetF64(const std::string& bytes, size_t& at) {
  if (at + 8 > bytes.size()) throw std::runtime_error("truncated record");
  double v;
  std::memcpy(&v, bytes.data() + at, 8);
  at += 8;
  return v;
}
/// @throws std::runtime_error "truncated record" if the bytes end early.
inline std::string GetString(const std::string& bytes, size_t& at) {
  const std::uint64_t n = GetU64(bytes, at);
  if (n > bytes.size() - at) throw std::runtime_error("truncated record");
  std::string s = bytes.substr(at, n);
  at += n;
  return s;
}

}  // namespace tra
