// Deterministic random numbers for the simulator: a splitmix64 stream (Rng) for the room layout
// and stateless counter hashes (hash_uniform, hash_normal) for per-pixel sensor noise, so that a
// pixel's noise depends only on (seed, view, pixel) and never on thread timing or call order.
// Hand-written (std:: distributions differ between standard libraries, which would break the
// bit-for-bit reproducibility the simulator promises).
#pragma once

#include <cstdint>

namespace scenelab::sim {

/// The splitmix64 finaliser: a bijective 64-bit mix.
std::uint64_t mix64(std::uint64_t x);
/// Hash of a pair, order-sensitive.
std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b);
/// Hash of four values (seed, view, pixel, salt), for stateless per-pixel noise.
std::uint64_t hash4(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d);
/// Uniform in [0, 1) from the top 53 bits of h.
double to_unit(std::uint64_t h);
/// Standard normal from two hashes (Box-Muller).
double hash_normal(std::uint64_t h);

/// A seeded stream: uniform, integer, Bernoulli and normal draws.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(mix64(seed ^ 0x5ce1ab5eedULL)) {}
  std::uint64_t next();
  double uniform() { return to_unit(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Integer in [lo, hi] (inclusive).
  int uniform_int(int lo, int hi);
  bool bernoulli(double p) { return uniform() < p; }
  double normal();
  double normal(double mean, double sd) { return mean + sd * normal(); }
  /// A new independent stream derived from this one and `salt`.
  Rng fork(std::uint64_t salt) { return Rng(hash_combine(next(), salt)); }

 private:
  std::uint64_t state_;
};

}  // namespace scenelab::sim

#include "scenelab/sim/detail/random_impl.hpp"
