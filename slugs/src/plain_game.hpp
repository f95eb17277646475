// A GR(1) game whose parts an analysis replaces at will (--analyzeAssumptions,
// --computeWeakenedSafetyAssumptions, --analyzeSafetyLivenessInteraction), solved by the
// literal triple fixpoint, every iterate kept where an analysis reads it.
#pragma once

#include <bdd.h>

#include <vector>

#include "game.hpp"

namespace gk {

/// The parts of a GR(1) specification as plain (monolithic) BDDs over the layout of game.hpp
/// (cur_var / next_var of each bit), with room for extra output bits an analysis adds.
/// Goal lists may be empty (then no environment goal, or no system goal, is there at all,
/// which SLUGS's loops allow; the constructor fills both with the spec's, TRUE when absent).
class PlainGame {
public:
    /// The parts of `g` (rho_e as one BDD); `extra_outputs` more output bits are appended
    /// after the spec's (BDD variables cur_var(n), next_var(n), ... for n = num_bits),
    /// unconstrained by every part.
    /// Reordering: the solves sift the variable order at g's checkpoints (g must not be
    /// frozen for that; the results never depend on the order).
    PlainGame(Game& g, int extra_outputs = 0);
    ~PlainGame();
    PlainGame(const PlainGame&) = delete;
    PlainGame& operator=(const PlainGame&) = delete;

    bdd env_init, sys_init, env_trans, sys_trans;
    std::vector<bdd> env_goals, sys_goals;
    bdd cube_cur_in, cube_cur_out, cube_next_in, cube_next_out, cube_cur;
    int num_bits;  ///< the spec's bits plus the extra ones

    /// f over unprimed bits renamed to primed ones, and back.
    bdd prime(const bdd& f) const { return bdd_replace(f, to_next_); }
    bdd unprime(const bdd& f) const { return bdd_replace(f, to_cur_); }

    /// The controllable predecessor of a set of transitions T (over x, y, x', y'):
    ///   cpre(T) = forall x'. (rho_e -> exists y'. (rho_s & T)).
    bdd cpre(const bdd& transitions) const;

    /// The system's winning positions W (Bloem et al., JCSS 2012, eq. (6), goals read on
    /// transitions as SLUGS does):
    ///   W = nu Z. /\_j mu Y. \/_i nu X. cpre((J^s_j & Z') | Y' | (!J^e_i & X'))
    /// With no environment goal the disjunction is empty (every mu Y is FALSE).
    bdd winning() const;

    /// SLUGS's default initial condition: forall x. theta_e -> exists y. theta_s & W.
    bool standard_initial(const bdd& w) const;
    /// --sysInitRoboticsSemantics's: forall x, y. theta_e & theta_s -> W.
    bool robotics_initial(const bdd& w) const;

    /// A safe point for g's dynamic reordering (Game::checkpoint); `force` sifts now.
    void checkpoint(bool force = false) const { game_->checkpoint(force); }
    /// Whether the one forced sifting after the first layer of the first solve is done.
    mutable bool sifted_first_layer = false;

private:
    Game* game_;
    bddPair* to_next_ = nullptr;
    bddPair* to_cur_ = nullptr;
};

/// The nu X fixpoints of one iteration of nu Z: x[j][k][i] is X of system goal j, round k
/// of its mu Y, environment goal i.
using XTable = std::vector<std::vector<std::vector<bdd>>>;

/// The iterates of mu Y of every system goal in the last (fixpoint) iteration of nu Z, as
/// --analyzeAssumptions reads them (reactive distances), with the transitions found there.
struct ReactiveDistances {
    bdd winning;  ///< Z (with stop_if_lost and complete == false: an iterate above it)
    /// false when stop_if_lost stopped the nu Z early (the spec is unrealizable); then
    /// distance, paths and x are empty.
    bool complete = true;
    /// With complete == false: the system goal after whose mu Y the initial condition failed.
    int lost_at_goal = -1;
    /// distance[j][k]: Y of goal j after round k+1 of its mu Y (the last round, which finds
    /// the fixpoint, repeats the previous value): the positions from which the system can
    /// force a J^s_j transition (into Z) within k+1 "reactive steps".
    std::vector<std::vector<bdd>> distance;
    /// paths[j][k] (keep_paths only): in that round, the union over i of
    /// rho_s & (live | (!J^e_i & X_i')), with live = (J^s_j & Z') | Y_k' and X_i the nu X
    /// fixpoint of environment goal i.
    std::vector<std::vector<bdd>> paths;
    /// The nu X fixpoints of the last iteration of nu Z (a warm start for a harder game).
    XTable x;
};

/// Where a solve may start: sets known to contain the fixpoints it computes (see
/// plain_game.cpp for why each start gives the same limits).
struct WarmStart {
    bdd z = bddtrue;                ///< a superset of W
    const XTable* x = nullptr;      ///< supersets of the X fixpoints of W's last nu Z iteration
    /// env_goal[i]: the index in x's third dimension of this game's environment goal i
    /// (empty: the same index).
    std::vector<int> env_goal;
    /// With stop_if_lost: the system goal whose mu Y each iteration of nu Z computes first (-1:
    /// goal order). Z's next iterate is the intersection of the goals' Y, each computed from
    /// the same Z, so the order changes no complete result, only where an unrealizable game
    /// is found lost: after the first goal whose Y makes the initial condition fail.
    int first_goal = -1;
};

/// W as PlainGame::winning computes it, keeping ReactiveDistances. Every mu Y starts from
/// FALSE in every iteration of nu Z, so each Y iterate is the one the fixpoint equation
/// defines. nu Z starts from start.z and each nu X from the X of the same round in the
/// previous iteration of nu Z (the first iteration: start.x, else TRUE): the limits are the
/// same as from TRUE when the start holds supersets of them, which is the caller's
/// precondition (a game whose rho_e and goal list are weaker than the start's, or equal).
/// keep_paths fills ReactiveDistances::paths; stop_if_lost stops as soon as an iterate of
/// nu Z fails SLUGS's standard initial condition (W is below it, so the spec is unrealizable).
/// It then says after which goal's mu Y (lost_at_goal); start.first_goal is computed first.
ReactiveDistances reactive_distances(const PlainGame& p, const WarmStart& start = WarmStart(), bool keep_paths = true,
                                     bool stop_if_lost = false);

}  // namespace gk
