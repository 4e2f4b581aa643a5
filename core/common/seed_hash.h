// Stable 64-bit hashing for everything drawn "at random but fixed" outside an episode's own
// stream: the train/test split of a dataset, the validation draw of a trainer. One mixing
// function (splitmix64's finaliser, Steele et al. 2014) so that every such draw is the same
// across platforms and releases.
#pragma once

#include <cstdint>

namespace densereward {

inline constexpr std::uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ULL;  // splitmix64's increment

// splitmix64's output function: a bijection that spreads every input bit over the output.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One step of splitmix64 from state x.
constexpr std::uint64_t splitmix64(std::uint64_t x) { return mix64(x + kGoldenGamma); }

}  // namespace densereward
