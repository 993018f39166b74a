// Deterministic random numbers for the generator: util/random.h's seeded
// SplitMix64 stream and hashes (per pixel, per frame), so that every file
// depends only on the seed, and a fast normal table for per-pixel noise.
#pragma once

#include <cstdint>

#include "mkpose/util/random.h"

namespace mkpose {

// A fast standard normal for per-pixel noise: 24 hash bits into a table of
// the inverse normal CDF (bin centres), good to the table's resolution.
class NormalTable {
 public:
  NormalTable();
  float operator()(uint64_t hash) const { return table_[(hash >> 40) & (kSize - 1)]; }
  // From 16 bits of a hash (three draws from one 64-bit hash).
  float From16(uint64_t bits) const { return table_[bits & (kSize - 1)]; }

 private:
  static constexpr int kSize = 1 << 16;
  float table_[kSize];
};

}  // namespace mkpose
