// The estimators' generator draws std::mt19937_64's sequence, and reads ahead without drawing.
#include <random>

#include <gtest/gtest.h>

#include "velopose/estimator/rng.h"

namespace velopose::estimator {
namespace {

TEST(Rng, DrawsTheStandardEnginesSequence) {
  for (const std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{5489}, std::uint64_t{0xFFFFFFFFFFFFFFFFULL},
                                   std::uint64_t{0x9E3779B97F4A7C15ULL}}) {
    std::mt19937_64 standard(seed);
    Mt19937_64 ours(seed);
    for (int i = 0; i < 5000; ++i) ASSERT_EQ(ours(), standard()) << "seed " << seed << ", draw " << i;
  }
  // The 10000th draw of the default seed, as the C++ standard gives it ([rand.predef]).
  Mt19937_64 d;
  d.discard(9999);
  EXPECT_EQ(d(), 9981545732273789042ULL);
}

TEST(Rng, PeekReadsTheNextDrawsWithoutDrawingThem) {
  Mt19937_64 a(7), b(7);
  // Across every offset into a block, and across the block's end.
  for (int round = 0; round < 700; ++round) {
    const std::size_t k = static_cast<std::size_t>(round * 37) % Mt19937_64::kBlock;
    const std::uint64_t ahead = a.Peek(k), first = a.Peek(0);
    ASSERT_EQ(a, b);
    Mt19937_64 c = a;
    c.discard(k);
    EXPECT_EQ(c(), ahead) << "round " << round;
    EXPECT_EQ(a(), first);
    EXPECT_EQ(b(), first);
    for (int skip = round % 5; skip > 0; --skip) (void)a(), (void)b();
  }
}

TEST(Rng, DiscardSkipsAsDrawingDoes) {
  std::mt19937_64 standard(3);
  Mt19937_64 ours(3);
  for (const unsigned long long z : {0ULL, 1ULL, 311ULL, 312ULL, 313ULL, 1000ULL, 5ULL}) {
    standard.discard(z);
    ours.discard(z);
    ASSERT_EQ(ours(), standard()) << "after discarding " << z;
  }
  // A standard distribution takes it as it takes the standard engine.
  std::mt19937_64 s2(11);
  Mt19937_64 o2(11);
  std::normal_distribution<double> n1(0.0, 1.0), n2(0.0, 1.0);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(n1(o2), n2(s2));
}

}  // namespace
}  // namespace velopose::estimator
