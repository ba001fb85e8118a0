#pragma once
// The estimators' random generator: MT19937-64, drawing the same sequence as std::mt19937_64 for
// the same seed (test_rng.cpp holds it), so any standard distribution takes it as well. What the
// standard engine lacks: the values of the next draws can be read before they are drawn (Peek,
// up to a block of 312 ahead), which lets the Scaling Series' sampler test a batch of candidate
// draws at once and then draw only those it uses; and the blocks are computed without a branch
// per word (the standard engine's branches on each word's lowest bit).

#include <array>
#include <cstddef>
#include <cstdint>

namespace velopose::estimator {

class Mt19937_64 {
 public:
  using result_type = std::uint64_t;
  static constexpr std::size_t kBlock = 312;  // words per block (the engine's state size)
  static constexpr result_type default_seed = 5489u;

  Mt19937_64() : Mt19937_64(default_seed) {}
  explicit Mt19937_64(result_type value) { seed(value); }
  // As std::mt19937_64::seed(value).
  void seed(result_type value);
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }

  result_type operator()() {
    if (index_ == kBlock) NextBlock();
    return Temper(blocks_[current_][index_++]);
  }
  // What the draw `k` draws after the next one returns (k = 0: the next draw), without drawing
  // anything; k < kBlock.
  result_type Peek(std::size_t k) {
    const std::size_t i = index_ + k;
    if (i < kBlock) return Temper(blocks_[current_][i]);
    if (!ahead_) ComputeAhead();
    return Temper(blocks_[1 - current_][i - kBlock]);
  }
  // Draws z values and forgets them.
  void discard(unsigned long long z);

  // Whether both will draw the same sequence from here.
  friend bool operator==(const Mt19937_64& a, const Mt19937_64& b) {
    return a.index_ == b.index_ && a.blocks_[a.current_] == b.blocks_[b.current_];
  }
  friend bool operator!=(const Mt19937_64& a, const Mt19937_64& b) { return !(a == b); }

 private:
  static result_type Temper(result_type y) {
    y ^= (y >> 29) & 0x5555555555555555ULL;
    y ^= (y << 17) & 0x71D67FFFEDA60000ULL;
    y ^= (y << 37) & 0xFFF7EEE000000000ULL;
    y ^= y >> 43;
    return y;
  }
  // The block after the current one, into the other buffer (ahead_).
  void ComputeAhead();
  void NextBlock() {
    if (!ahead_) ComputeAhead();
    current_ = 1 - current_;
    ahead_ = false;
    index_ = 0;
  }

  std::array<std::array<result_type, kBlock>, 2> blocks_;
  int current_ = 0;
  bool ahead_ = false;
  std::size_t index_ = kBlock;
};

}  // namespace velopose::estimator
