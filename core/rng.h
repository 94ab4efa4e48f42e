#pragma once
// Seeded, splittable random streams (xoshiro256** seeded through SplitMix64).
//
// A stream is named by its seed path: Rng(seed).split("dropout").split(3). A child depends only
// on the parent's *seed path*, never on how many numbers the parent has drawn, so adding a draw in
// one part of the program does not change the numbers of another. All distributions are written
// here (not std::*_distribution) so the same seed gives the same numbers with any standard library.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace nerp {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0);

  // Independent child streams.
  Rng split(std::uint64_t key) const;
  Rng split(std::string_view name) const;

  // Inline: dropout draws one number per activation (millions per planning decision).
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  std::uint64_t operator()() { return next_u64(); }
  static constexpr std::uint64_t min() { return 0; }
  static constexpr std::uint64_t max() { return ~std::uint64_t{0}; }

  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi);                                           // [lo, hi)
  float uniformf() { return static_cast<float>(uniform()); }
  double normal();                       // standard normal (Box-Muller, no cached pair)
  std::uint64_t below(std::uint64_t n);  // uniform integer in [0, n), unbiased; n > 0
  bool bernoulli(double p) { return uniform() < p; }

  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }

  // Full state (seed path + generator position) as text, for checkpoints.
  std::string state() const;
  // Restores a state() string; throws nerp::Error naming the problem if it is malformed.
  void set_state(const std::string& s);

  std::uint64_t key() const { return key_; }
  bool operator==(const Rng& o) const { return key_ == o.key_ && s_ == o.s_; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t key_;  // identifies the seed path; children are derived from it
  std::array<std::uint64_t, 4> s_;
};

}  // namespace nerp
