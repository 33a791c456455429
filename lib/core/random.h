// SplitMix64 (Steele, Lea and Flood, 2014): a small, portable 64-bit hash and generator. tempo draws its
// seeds, splits and batches with it, because std::shuffle and the std distributions give different results
// on different standard libraries and the outputs must not.
#pragma once

#include <cstdint>

namespace tempo {

constexpr uint64_t kSplitMixIncrement = 0x9e3779b97f4a7c15ULL;

// The hash of x.
constexpr uint64_t SplitMix64(uint64_t x) {
  x += kSplitMixIncrement;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The next number of the generator whose state is `state`, advancing it.
inline uint64_t SplitMixNext(uint64_t& state) {
  const uint64_t r = SplitMix64(state);
  state += kSplitMixIncrement;
  return r;
}

// Uniform in [0, 1), 53 bits.
inline double SplitMixUniform(uint64_t& state) {
  return static_cast<double>(SplitMixNext(state) >> 11) * 0x1.0p-53;
}

}  // namespace tempo
