// The symbolic GR(1) game: BuDDy set-up, variable layout and the specification as BDDs.
#pragma once

#include <bdd.h>

#include <string>
#include <vector>

#include "resources.hpp"
#include "spec.hpp"

namespace gk {

/// The variable layout: bit k owns BDD variables 2p (its current, unprimed copy) and 2p + 1
/// (its next, primed copy), p = block_of_bit[k], its block's place in the initial order
/// (initial_bit_order, order.hpp; set by the Game's constructor, one Game at a time as BuDDy
/// itself). The two are adjacent and kept together by a reordering block, so renaming between
/// them (bdd_replace) never has to move nodes across levels. Bits past the layout (extra
/// outputs of an analysis) own 2k and 2k + 1.
struct VariableLayout {
    std::vector<int> block_of_bit, bit_of_block;
};
extern VariableLayout g_layout;
/// Makes `bit_order` (every bit once, top first) the layout.
void set_variable_layout(const std::vector<int>& bit_order);
inline int block_of_bit(int bit) {
    return bit < static_cast<int>(g_layout.block_of_bit.size()) ? g_layout.block_of_bit[static_cast<size_t>(bit)] : bit;
}
/// BDD variable of the current copy of bit k, and of its next copy.
inline int cur_var(int bit) { return 2 * block_of_bit(bit); }
inline int next_var(int bit) { return 2 * block_of_bit(bit) + 1; }
/// The bit that owns BDD variable `var`, and whether `var` is its next copy.
inline int bit_of_var(int var) {
    const int block = var / 2;
    return block < static_cast<int>(g_layout.bit_of_block.size()) ? g_layout.bit_of_block[static_cast<size_t>(block)] : block;
}
inline bool is_next_var(int var) { return var % 2 == 1; }

/// Options of the BDD package.
struct BddOptions {
    bool reorder = true;   ///< dynamic variable reordering (sifting over the x/x' blocks)
    bool verbose = false;  ///< report reordering and garbage collections on stderr
    MemoryLimit limit;     ///< bound on the node table (--max-memory); none by default
};

/// The BDDs of the first `count` nodes of the formula pool of `spec` (children precede
/// parents, so one pass translates them). With `only`, just the nodes k with (*only)[k] set
/// (the set must be closed under children); the others stay bddfalse. BuDDy must be set up
/// (a Game exists).
std::vector<bdd> translate_nodes(const Spec& spec, size_t count, const std::vector<char>* only = nullptr);

/// The BDD of every formula line of `spec`, section by section (out[section][line]), over
/// the variable layout above (translate_nodes over the whole pool).
std::vector<std::vector<bdd>> translate_lines(const Spec& spec);

/// A conjunction of ENV_TRANS lines (rho_e, or the part of it a sub-specification keeps),
/// kept as clusters so that quantifying x' can be done cluster by cluster (early
/// quantification):
///   forall x'. (C_1 & ... & C_n -> M) = forall Q_1. (C_1 -> ... forall Q_n. (C_n -> M) ...)
/// where Q_k, the primed inputs quantified at C_k, are mentioned by no outer cluster C_l,
/// l < k (inner ones may share them: a bit is quantified once, at the outermost cluster that
/// mentions it; the schedule is computed from the lines' supports, game.cpp). Primed inputs
/// that no line mentions are quantified innermost. The conjunction itself is never built as one BDD: on the authors'
/// two-obstacle spec it is the largest BDD of the run, and every sifting would carry it.
class EnvClusters {
public:
    EnvClusters() = default;
    /// Clusters of the conjunction of `lines` (BDDs over x, y, x'), for `n_in` input bits.
    EnvClusters(const std::vector<bdd>& lines, int n_in);
    /// forall x'. (C_1 & ... & C_n -> m).
    bdd forall(const bdd& m) const;
    /// exists x'. (C_1 & ... & C_n & m).
    bdd exists(const bdd& m) const;
    /// The conjunction restricted to one state `here` (a cube over unprimed bits).
    bdd at(const bdd& here) const;
    /// AND over the connected components K (clusters sharing primed inputs) of
    /// exists v. AND_{k in K} C_k, v a cube (of the current bits): a superset of the primed
    /// inputs the conjunction can take.
    bdd image(const bdd& v) const;
    /// The conjunction as one BDD (for tests and statistics only).
    bdd conjunction() const;
    size_t size() const { return parts_.size(); }
    /// Drops the BDDs (before bdd_done).
    void clear() { parts_.clear(), cubes_.clear(), comps_.clear(); }
    /// Node count of each cluster, outermost first.
    std::vector<int> node_counts() const;
    /// The clusters, outermost first, and the primed inputs quantified at each.
    const std::vector<bdd>& parts() const { return parts_; }
    const std::vector<bdd>& cubes() const { return cubes_; }

private:
    std::vector<bdd> parts_, cubes_;  ///< clusters of rho_e and the primed inputs quantified at each, outermost first
    std::vector<int> comps_;          ///< component (of "shares a primed input") of each cluster
};

class Game;

/// The controllable predecessor of a game whose every nu X is one step,
///   cpre(T) = forall x'. (rho_e -> exists y'. (B & T'))    (B: rho_s, or its factor B)
/// with the single-valued clusters of rho_e quantified inside the relational product, exact
/// on the reachable states only: for the realizability verdict (docs/slugs.md, "Levers,
/// ninth round").
///
/// A cluster C_k that is a component of its own (no other cluster mentions its primed inputs
/// Q_k, so it reads only current bits besides them) is single-valued at a state where it allows
/// exactly one value phi(x, y) of Q_k. There forall Q_k. (C_k -> M) = exists Q_k. (C_k & M) =
/// M[Q_k := phi], a substitution, which commutes with the other clusters' forall; so the fused
/// clusters F join exists y' in one bdd_appex of (B & C_F) with T'. Where a fused cluster allows
/// no value the environment has no move (cpre TRUE). Where one allows several, the old form is
/// needed; it is used on the reachable such states only (N, computed once). A reachable
/// state's cpre reads its target at successors, which are reachable, and the initial
/// condition reads initial states, so every iterate of the fixpoint is exact on N whatever
/// cpre() gives elsewhere (TRUE on the unreachable multi-valued states), and so is the verdict.
class FusedCpre {
public:
    FusedCpre() = default;
    /// For `trans` (rho_s's factor B) and the Game's clusters of rho_e. Fuses the clusters
    /// whose multi-valued reachable states are under 1/16 of their single-valued ones; active()
    /// is false when none qualifies or the reachable states take more than 100 image steps
    /// (then cpre() must not be called).
    FusedCpre(const Game& g, const bdd& trans, bool verbose);
    bool active() const { return active_; }
    /// cpre(T) for T' = `target_primed`: exact on the reachable states.
    bdd cpre(const bdd& target_primed) const;
    /// N (over unprimed bits; an over-approximation of the reachable states, closed under
    /// successors).
    const bdd& reachable() const { return reachable_; }

private:
    bool active_ = false;
    bdd reachable_;
    bdd rel_;        ///< B & C_F where every fused cluster is single-valued (over x, y, x', y')
    bdd rel_cube_;   ///< y' and the fused clusters' primed inputs
    bdd no_value_;   ///< the states where some fused cluster allows no value (over x, y)
    bdd unread_;     ///< the unreachable multi-valued states (over x, y, x'): cpre() is TRUE there
    bdd multi_;      ///< the reachable multi-valued states (over x, y, x')
    bdd multi_rel_;  ///< B & multi_
    bdd cube_next_out_;
    std::vector<bdd> multi_parts_, multi_cubes_;  ///< C_k & multi_ and Q_k, per fused cluster
    std::vector<bdd> rest_parts_, rest_cubes_;    ///< the other clusters, outermost first, and their schedule's cubes
    bdd free_;       ///< primed inputs that no cluster mentions (quantified universally)
};

/// The game of a Spec (Bloem et al., JCSS 2012, Sec. 3): theta_e, theta_s, rho_e, rho_s as
/// BDDs, the liveness goals (never empty: an empty section is the single goal TRUE), and
/// the cubes and renamings the fixpoint algorithms need.
class Game {
public:
    /// Initialises BuDDy (once per process) with a node table sized from the spec, and
    /// translates every section into a BDD.
    Game(const Spec& spec, const BddOptions& opts);
    ~Game();
    Game(const Game&) = delete;
    Game& operator=(const Game&) = delete;

    const Spec& spec;
    int n_in, n_out;
    bdd env_init, sys_init, sys_trans;
    /// rho_e restricted to one state `here` (a cube over unprimed bits): the conjunction of
    /// the restricted clusters (rho_e is kept as EnvClusters, never as one BDD).
    bdd env_trans_at(const bdd& here) const { return env_.at(here); }
    /// rho_e as one BDD (the conjunction of the clusters); built on demand, for tests and
    /// statistics only.
    bdd env_trans() const { return env_.conjunction(); }
    /// rho_e, clustered.
    const EnvClusters& env_clusters_of() const { return env_; }
    std::vector<bdd> env_goals, sys_goals;

    bdd cube_cur_in, cube_cur_out, cube_cur;        ///< x, y, x&y
    bdd cube_next_in, cube_next_out, cube_next;     ///< x', y', x'&y'

    /// f with every unprimed bit renamed to its primed copy (f over unprimed bits only).
    bdd prime(const bdd& f) const { return bdd_replace(f, to_next_); }
    /// f with every primed bit renamed to its unprimed copy (f over primed bits only).
    bdd unprime(const bdd& f) const { return bdd_replace(f, to_cur_); }

    /// forall x'. (rho_e -> m), by early quantification over the clusters of ENV_TRANS
    /// (EnvClusters); equal to bdd_appall(env_trans, m, imp, x').
    bdd forall_env(const bdd& m) const { return env_.forall(m); }
    /// exists x'. (rho_e & m), by early quantification over the same clusters
    /// (exists Q_1. (C_1 & ... exists Q_n. (C_n & m))).
    bdd exists_env(const bdd& m) const { return env_.exists(m); }
    size_t env_clusters() const { return env_.size(); }

    /// The inputs the environment can ever move to, over unprimed input bits:
    /// unprime(AND_k exists x, y. C_k) for the clusters C_k of rho_e (a superset of the
    /// image exists x, y. rho_e, equal to it when the clusters share no current bit).
    /// Values outside it are never an environment's next input (on the belief specs:
    /// the 7-bit encodings above a cell index's range, the cells no obstacle can enter).
    bdd env_range;
    /// prime(f) for f over unprimed bits, with f first simplified (Coudert-Madre restrict,
    /// bdd_simplify) to env_range: the result agrees with prime(f) wherever x' lies in the
    /// range, and is free elsewhere. Exact as a target of the controllable predecessor:
    /// in forall x'. (rho_e -> exists y'. (rho_s & T)) only the x' that rho_e allows
    /// matter, and those lie in the range. The simplified BDD is usually smaller, and
    /// forall_env pays for its size (docs/slugs.md, third round).
    bdd prime_target(const bdd& f) const { return prime(bdd_simplify(f, env_range)); }

    /// The literal of the given BDD variable with value `v`.
    static bdd literal(int var, bool v) { return v ? bdd_ithvar(var) : bdd_nithvar(var); }

    /// Switches dynamic reordering off (explicit extraction wants stable BDD sizes only).
    void freeze_order() { reorder_ = false; }

    /// A safe point between BDD operations: sifts the variable order (x/x' blocks) when
    /// `force`, or, once four times the nodes the last sifting produced have been produced
    /// since, when the live nodes after the last garbage collection have doubled or 300K
    /// nodes have been produced. Work is counted in nodes, not time, so the schedule is
    /// deterministic. Reordering changes only speed, never a result.
    void checkpoint(bool force = false);
    int reorderings = 0;

private:
    bool reorder_ = true;
    long reorder_threshold_ = 0;
    /// Work between siftings, in BDD nodes produced (checkpoint): the count at the end of
    /// the last sifting, and what that sifting produced.
    long last_work_end_ = 0, last_sift_work_ = 0;
    static constexpr double kSiftRatio = 4.0;
    static constexpr long kSiftFloor = 300000;
    bddPair* to_next_ = nullptr;
    bddPair* to_cur_ = nullptr;
    EnvClusters env_;  ///< rho_e

};

}  // namespace gk
