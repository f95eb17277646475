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
    PlainGame(const Game& g, int extra_outputs = 0);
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

private:
    bddPair* to_next_ = nullptr;
    bddPair* to_cur_ = nullptr;
};

/// The iterates of mu Y of every system goal in the last (fixpoint) iteration of nu Z, as
/// --analyzeAssumptions reads them (reactive distances), with the transitions found there.
struct ReactiveDistances {
    bdd winning;  ///< Z
    /// distance[j][k]: Y of goal j after round k+1 of its mu Y (the last round, which finds
    /// the fixpoint, repeats the previous value): the positions from which the system can
    /// force a J^s_j transition (into Z) within k+1 "reactive steps".
    std::vector<std::vector<bdd>> distance;
    /// paths[j][k]: in that round, the union over i of rho_s & (live | (!J^e_i & X_i')),
    /// with live = (J^s_j & Z') | Y_k' and X_i the nu X fixpoint of environment goal i.
    std::vector<std::vector<bdd>> paths;
};

/// W as PlainGame::winning computes it, keeping ReactiveDistances. Every nu X starts from
/// TRUE and every mu Y from FALSE in every iteration of nu Z (no recycling), so each
/// iterate is the one the fixpoint equation defines.
ReactiveDistances reactive_distances(const PlainGame& p);

}  // namespace gk
