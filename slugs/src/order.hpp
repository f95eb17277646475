// The initial variable order: where each bit's {x, x'} block starts (docs/slugs.md,
// "Algorithm", and "Levers, tenth round").
#pragma once

#include <vector>

#include "spec.hpp"

namespace gk {

/// The bits of `spec`, top of the BDD order first: their numbering (inputs, then outputs),
/// except that the integer variables used as binary coordinates are interleaved, most
/// significant bit first. An integer variable is a run of consecutive bits named
/// `name@0[.lo.hi]`, `name@1`, ... (SLUGS's structured convention, least significant bit
/// first) or `name0`, `name1`, ...; it is a binary coordinate when it has at least two bits,
/// its range is the full binary range (0 to 2^w - 1, or none given) and the formula adds to
/// it: some XOR joins one of its bits (a literal) with a compound formula, the sum bit of a
/// successor or an adder. Two or more coordinates of the same width form a class, placed
/// where its first variable would be: bit w-1 of each, then bit w-2 of each, and so on.
/// Every other bit keeps its place (a lone coordinate too). Why: a set of grid cells is then ordered as a quadtree (the high
/// bits of every coordinate split the grid first), which keeps the fixpoint's regions small
/// (evasion-32: 0.09 s against 0.34 s); cell numbers of a compiled map (a range that is not
/// a power of two) are not coordinates, and interleaving them made the paper's belief specs
/// up to 2x slower.
std::vector<int> initial_bit_order(const Spec& spec);

}  // namespace gk
