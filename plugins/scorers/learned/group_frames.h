// GroupFrames: the frames of one candidate group as the trainer keeps them in memory. Every
// candidate has the same number of frames (views x (history + 1), each `per` bytes at the model's
// side); a frame that every candidate of the group has byte for byte is kept once. In MPC's groups
// that is the oldest history frame of each view when a decision lasts history x stride seconds (the
// state all candidates start from): at history 2 a third of a group's memory. Hand-written because
// it is a layout, not an algorithm a library offers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace densereward::learned {

class GroupFrames {
 public:
  GroupFrames() = default;
  // frames[c * per_candidate + f]: candidate c's frame f, `per` bytes each.
  GroupFrames(const std::vector<std::vector<std::uint8_t>>& frames, std::size_t per_candidate,
              std::size_t per)
      : per_(per), slot_(per_candidate) {
    if (per_candidate == 0 || frames.size() % per_candidate != 0)
      throw std::invalid_argument("GroupFrames: " + std::to_string(frames.size()) +
                                  " frames are not whole candidates of " +
                                  std::to_string(per_candidate));
    for (const auto& f : frames)
      if (f.size() != per)
        throw std::invalid_argument("GroupFrames: a frame of " + std::to_string(f.size()) +
                                    " bytes, not " + std::to_string(per));
    const std::size_t K = frames.size() / per_candidate;
    long own = 0, shared = 0;
    for (std::size_t f = 0; f < per_candidate; ++f) {
      bool same = true;
      for (std::size_t c = 1; c < K && same; ++c)
        same = std::memcmp(frames[c * per_candidate + f].data(), frames[f].data(), per) == 0;
      if (same) {
        slot_[f] = -1 - shared++;
        shared_.insert(shared_.end(), frames[f].begin(), frames[f].end());
      } else {
        slot_[f] = own++;
      }
    }
    own_per_candidate_ = static_cast<std::size_t>(own);
    own_.reserve(K * own_per_candidate_ * per);
    for (std::size_t c = 0; c < K; ++c)
      for (std::size_t f = 0; f < per_candidate; ++f)
        if (slot_[f] >= 0)
          own_.insert(own_.end(), frames[c * per_candidate + f].begin(),
                      frames[c * per_candidate + f].end());
  }

  // Candidate c's frame f (`per` bytes).
  [[nodiscard]] const std::uint8_t* frame(std::size_t c, std::size_t f) const {
    const long s = slot_[f];
    return s < 0 ? shared_.data() + static_cast<std::size_t>(-1 - s) * per_
                 : own_.data() + (c * own_per_candidate_ + static_cast<std::size_t>(s)) * per_;
  }
  // The frames every candidate shares, kept once.
  [[nodiscard]] std::size_t shared_frames() const { return shared_.size() / (per_ ? per_ : 1); }
  [[nodiscard]] std::size_t bytes() const { return own_.size() + shared_.size(); }

 private:
  std::size_t per_ = 0, own_per_candidate_ = 0;
  // Per frame: >= 0 its index among a candidate's own frames; < 0: -1 - its index in shared_.
  std::vector<long> slot_;
  std::vector<std::uint8_t> own_, shared_;
};

}  // namespace densereward::learned
