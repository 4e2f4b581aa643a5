// Stable 64-bit hashing for everything drawn "at random but fixed" outside an episode's own
// stream: episode seeds, the train/test split of a dataset, the validation draw of a trainer. One mixing
// function (splitmix64's finaliser, Steele et al. 2014) so that every such draw is the same
// across platforms and releases.
#pragma once

#include <cstdint>
#include <string_view>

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

// The seed of item (a, b) of a run with seed `run_seed`, under a domain tag ("episode", "mpc"):
// a chain of mixes, so runs of different seeds share no item seed (unlike run_seed + offset,
// where seed 1's item 100 is seed 101's item 0). 53 bits, so that JSON readers that hold numbers
// as doubles (Python's json keeps ints, JavaScript does not) read every seed exactly.
constexpr std::uint64_t kDerivedSeedBits = 53;
constexpr std::uint64_t derive_seed(std::uint64_t domain, std::uint64_t run_seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = mix64(domain ^ kGoldenGamma);
  h = mix64(h ^ run_seed);
  h = mix64(h + kGoldenGamma * (a + 1));
  h = mix64(h + kGoldenGamma * (b + 1));
  return h >> (64 - kDerivedSeedBits);
}

// FNV-1a, 64 bits: a text's number, the same with any standard library (std::hash is not). For
// names drawn on (a task in a validation draw) and fingerprints (a config's text). `basis` is
// FNV's offset basis unless a caller must keep the numbers it has already written.
inline constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;
constexpr std::uint64_t fnv1a64(std::string_view text, std::uint64_t basis = kFnvOffsetBasis) {
  std::uint64_t h = basis;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

// Domain tags of derive_seed: an episode slot's seeds, and MPC episodes.
inline constexpr std::uint64_t kEpisodeSeedDomain = 0x657069736f6465ULL;  // "episode"
inline constexpr std::uint64_t kMpcSeedDomain = 0x6d7063ULL;              // "mpc"

}  // namespace densereward
