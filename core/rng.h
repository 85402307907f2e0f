// Seeded, platform-independent randomness. std:: distributions are implementation-
// defined, so janus draws from its own: the same seed gives the same numbers on every
// machine and standard library.
#pragma once

#include <cstdint>
#include <string>

namespace janus {

// 64-bit FNV-1a of a string, for deriving seeds and content keys.
uint64_t HashString(const std::string& s, uint64_t h = 1469598103934665603ULL);
// Mixes a seed with a stream name: child seeds for independent uses.
uint64_t DeriveSeed(uint64_t seed, const std::string& stream);

// xoshiro256** seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { Seed(seed); }
  void Seed(uint64_t seed);
  uint64_t Next();
  double Uniform();                           // [0, 1)
  double Uniform(double lo, double hi);       // [lo, hi)
  int UniformInt(int lo, int hi);             // [lo, hi] inclusive
  double Normal(double mean = 0, double stddev = 1);  // Box-Muller
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

// The process-wide test/default RNG seed; the shared gtest main resets it per test.
void SetGlobalSeed(uint64_t seed);
uint64_t GlobalSeed();

}  // namespace janus
