#include "montecarlo/random.hpp"

#include <stdexcept>

namespace tra::montecarlo {

Permutation::Permutation(std::uint64_t n, std::uint64_t key) : n_(n) {
  if (n == 0) throw std::invalid_argument("Permutation: n must be >= 1");
  half_bits_ = 1;
  while (half_bits_ < 32 && (std::uint64_t{1} << (2 * half_bits_)) < n) ++half_bits_;
  half_mask_ = (std::uint64_t{1} << half_bits_) - 1;
  for (int r = 0; r < 6; ++r) round_keys_[r] = Derive(key, static_cast<std::uint64_t>(r));
}

std::uint64_t Permutation::Encrypt(std::uint64_t x) const {
  std::uint64_t left = x >> half_bits_, right = x & half_mask_;
  for (std::uint64_t k : round_keys_) {
    const std::uint64_t next = left ^ (Mix(right ^ k) & half_mask_);
    left = right;
    right = next;
  }
  return (left << half_bits_) | right;
}

std::uint64_t Permutation::operator()(std::uint64_t i) const {
  if (i >= n_) throw std::out_of_range("Permutation: index out of range");
  // Cycle walking: the domain holds fewer than 4n values, so on average
  // fewer than 4 rounds of encryption are needed.
  std::uint64_t x = Encrypt(i);
  while (x >= n_) x = Encrypt(x);
  return x;
}

}  // namespace tra::montecarlo
