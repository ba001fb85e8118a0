#include "velopose/estimator/rng.h"

namespace velopose::estimator {

namespace {

constexpr std::size_t kN = Mt19937_64::kBlock, kM = 156;
constexpr std::uint64_t kUpper = ~std::uint64_t{0} << 31, kLower = ~kUpper, kA = 0xB5026F5AA96619E9ULL;

// One word of the twist: x's upper bit and y's lower 31, shifted, A added where odd, onto z.
inline std::uint64_t Twist(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  const std::uint64_t v = (x & kUpper) | (y & kLower);
  return z ^ (v >> 1) ^ ((std::uint64_t{0} - (v & 1)) & kA);
}

}  // namespace

void Mt19937_64::seed(result_type value) {
  std::array<result_type, kBlock>& x = blocks_[0];
  x[0] = value;
  for (std::size_t i = 1; i < kN; ++i) x[i] = 6364136223846793005ULL * (x[i - 1] ^ (x[i - 1] >> 62)) + i;
  current_ = 0;
  ahead_ = false;
  index_ = kBlock;
}

// The standard engine's in-place twist, written into the other buffer: word i of the new block
// takes words i and i + 1 of the old one and word i + 156, old below the block's middle, new above.
void Mt19937_64::ComputeAhead() {
  const std::uint64_t* __restrict old = blocks_[current_].data();
  std::uint64_t* __restrict next = blocks_[1 - current_].data();
  for (std::size_t i = 0; i < kN - kM; ++i) next[i] = Twist(old[i], old[i + 1], old[i + kM]);
  for (std::size_t i = kN - kM; i < kN - 1; ++i) next[i] = Twist(old[i], old[i + 1], next[i + kM - kN]);
  next[kN - 1] = Twist(old[kN - 1], next[0], next[kM - 1]);
  ahead_ = true;
}

void Mt19937_64::discard(unsigned long long z) {
  while (z > 0) {
    if (index_ == kBlock) NextBlock();
    const std::size_t step = z < kBlock - index_ ? static_cast<std::size_t>(z) : kBlock - index_;
    index_ += step;
    z -= step;
  }
}

}  // namespace velopose::estimator
