#include "core/rng.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"

namespace nerp {
namespace {

std::uint64_t splitmix(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Rng::Rng(std::uint64_t seed) : key_(seed) {
  std::uint64_t x = seed;
  for (auto& w : s_) w = splitmix(x);
}

Rng Rng::split(std::uint64_t key) const {
  std::uint64_t x = key_ ^ (0xd1b54a32d192ed03ULL * (key + 1));
  return Rng(splitmix(x));
}

Rng Rng::split(std::string_view name) const {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return split(h);
}

double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}

double Rng::normal() {
  // 1 - u keeps the log argument in (0, 1].
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::uint64_t Rng::below(std::uint64_t n) {
  NERP_CHECK(n > 0, "Rng::below: n must be positive");
  // Lemire's rejection keeps the result exactly uniform.
  const std::uint64_t threshold = (0 - n) % n;
  for (;;) {
    const std::uint64_t r = next_u64();
    if (r >= threshold) return r % n;
  }
}

std::string Rng::state() const {
  char buf[5 * 17 + 1];
  std::snprintf(buf, sizeof buf, "%016llx %016llx %016llx %016llx %016llx",
                static_cast<unsigned long long>(key_), static_cast<unsigned long long>(s_[0]),
                static_cast<unsigned long long>(s_[1]), static_cast<unsigned long long>(s_[2]),
                static_cast<unsigned long long>(s_[3]));
  return buf;
}

void Rng::set_state(const std::string& s) {
  std::istringstream in(s);
  std::uint64_t v[5];
  for (auto& x : v) {
    std::string word;
    if (!(in >> word) || word.size() != 16 ||
        word.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw Error("RNG state '" + s + "': expected 5 words of 16 hex digits");
    x = std::stoull(word, nullptr, 16);
  }
  std::string extra;
  if (in >> extra) throw Error("RNG state '" + s + "': trailing text '" + extra + "'");
  if ((v[1] | v[2] | v[3] | v[4]) == 0) throw Error("RNG state '" + s + "': all-zero generator");
  key_ = v[0];
  for (int i = 0; i < 4; ++i) s_[i] = v[i + 1];
}

}  // namespace nerp
