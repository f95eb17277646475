// The pseudo-random sequence that SLUGS's randomised choices draw from: the C library's
// rand() of glibc, never seeded (so seed 1). Reproducing it, rather than calling rand(),
// keeps our choices independent of whatever else in the process calls rand().
#pragma once

#include <cstdint>

namespace gk {

/// glibc's default rand() (random_r, TYPE_3: an additive lagged Fibonacci generator,
/// r_k = r_{k-31} + r_{k-3} mod 2^32, over a state of 31 words seeded by the Lehmer
/// generator r_i = 16807 r_{i-1} mod (2^31 - 1), r_31..r_33 = r_0..r_2; outputs are
/// r_k >> 1 from k = 344 on). With seed 1 the sequence starts 1804289383, 846930886, ...
class GlibcRandom {
public:
    explicit GlibcRandom(uint32_t seed = 1) {
        int64_t r = seed == 0 ? 1 : seed;
        state_[0] = static_cast<uint32_t>(r);
        for (int i = 1; i < 31; ++i) {
            r = (16807 * r) % 2147483647;
            if (r < 0) r += 2147483647;
            state_[i] = static_cast<uint32_t>(r);
        }
        for (int k = 0; k < 310; ++k) step();
    }

    /// The next value, in [0, 2^31).
    int next() { return static_cast<int>(step() >> 1); }

private:
    uint32_t state_[31];  ///< r_k is kept at index k mod 31
    int k_ = 3;           ///< index of the next r_k (k = 34 first: r_31..r_33 copy r_0..r_2)

    uint32_t step() {
        // Slot k mod 31 holds r_{k-31}; r_{k-3} is three slots back.
        const uint32_t v = state_[k_] + state_[(k_ + 28) % 31];
        state_[k_] = v;
        k_ = (k_ + 1) % 31;
        return v;
    }
};

}  // namespace gk
