// The slot plan: a `generate` run's dataset as a list of episode slots fixed before anything
// runs. Slot s has a mode (modes interleaved by their targets) and tries seeds
// derive_seed(episode, seed, s, r) for r = 0, 1, ... until one is accepted (core/common/seed_hash.h:
// datasets of different run seeds share no scene). A slot's episode thus depends on nothing but s, so the dataset is the same whatever the number of workers, however the slots
// are split into shards (`--shard K/N` takes the slots with s % N == K), and after any number of
// kills and resumes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/seed_hash.h"

namespace densereward {

struct SlotPlan {
  static constexpr int kMaxAttempts = 1000;  // seeds a slot may try

  std::uint64_t seed = 1;
  std::vector<int> mode_of;  // the whole run's slots: slot -> index of its mode
  std::vector<int> slots;    // this shard's slots in order; the position in it is the position in the shard files

  [[nodiscard]] std::uint64_t seed_of(int slot, int retry) const {
    return derive_seed(kEpisodeSeedDomain, seed, static_cast<std::uint64_t>(slot), static_cast<std::uint64_t>(retry));
  }
};

// The modes a config mixes, by name and weight.
struct ModeMix {
  std::string config;  // the config's file, for messages
  std::vector<std::string> names;
  std::vector<double> weights;
};

// Accepted episodes wanted per mode: `per_mode` each, or `total` split by weight (largest
// remainders, ties to the earlier mode); modes not in `only` (when it is not empty) get none.
// Throws ConfigError for a name in `only` that is not a mode of the mix.
std::vector<int> mode_targets(const ModeMix& mix, int total, int per_mode, const std::vector<std::string>& only);

// The mode of every slot: each next slot goes to the mode furthest behind its target, so the
// modes are interleaved evenly whatever their shares.
std::vector<int> interleave_modes(const std::vector<int>& targets);

// The plan of shard `shard_index` of `shard_count`.
SlotPlan make_slot_plan(const std::vector<int>& targets, std::uint64_t seed, int shard_index, int shard_count);

}  // namespace densereward
