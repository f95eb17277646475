// --computeWeakenedSafetyAssumptions (see weakened_safety.hpp).
#include "weakened_safety.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "explicit_util.hpp"
#include "lex_bdd.hpp"
#include "plain_game.hpp"
#include "resources.hpp"

namespace gk {
namespace {

/// One of SLUGS's variables: a bit, unprimed or primed.
struct Var {
    int bit;
    bool primed;
    int var() const { return primed ? next_var(bit) : cur_var(bit); }  ///< its BDD variable
    bdd literal() const { return bdd_ithvar(var()); }
};

/// A clause over the variables: +1 the literal v, -1 the literal !v, 0 absent. Compared as
/// vectors, clauses are in SLUGS's order of step 4 (-1 < 0 < 1 per variable).
using Literals = std::vector<signed char>;

/// The disjunction of c's literals: the negation of the cube that falsifies each of them
/// (De Morgan), so cube_of's bottom-up build serves it (each literal then adds one node).
bdd clause_bdd(const Literals& c, const std::vector<Var>& vars) {
    std::vector<int> falsify_vars;
    std::vector<bool> falsify_values;
    for (size_t i = 0; i < vars.size(); ++i)
        if (c[i] != 0) falsify_vars.push_back(vars[i].var()), falsify_values.push_back(c[i] < 0);
    return !cube_of(falsify_vars, falsify_values);
}

}  // namespace

void compute_weakened_safety(Game& g, std::ostream& out, bool verbose) {
    // --verbose: each step's CPU seconds and its counts on stderr (the report is unchanged).
    double t_step = cpu_seconds();
    int games = 0, shortcuts = 0;
    auto step_done = [&](const char* what, size_t items) {
        if (!verbose) return;
        const double now = cpu_seconds();
        std::fprintf(stderr, "[weaken] %s: %.3f s cpu, %zu items, %d games, %d without a game, %d live nodes\n", what,
                     now - t_step, items, games, shortcuts, bdd_getnodenum());
        t_step = now, games = 0, shortcuts = 0;
    };
    PlainGame p(g);
    const Spec& spec = g.spec;
    std::vector<Var> vars;
    for (int bit : spec.declaration_order) vars.push_back({bit, false}), vars.push_back({bit, true});
    // Every candidate rho_e the steps below test is weaker than (implied by) the last one
    // found realizable, `known` (step 1: exists v. A >= A; step 3: the clauses kept so far
    // and all later ones, with one clause fewer than `known`), or than rho_e itself. So its
    // W lies within known's, and its nu Z and nu X start from known's limits (WarmStart,
    // plain_game.cpp: same limits, same verdicts); an unrealizable one stops early.
    ReactiveDistances known = reactive_distances(p, WarmStart(), false);  // rho_e's, realizable or not
    // If rho_e itself is lost, so is every candidate (its W lies within rho_e's, and the
    // initial condition is monotone in W): no game to solve.
    const bool spec_realizable = p.standard_initial(known.winning);
    // The rho_e of the last candidate found realizable (at first rho_e): its W is known.winning.
    bdd known_env = p.env_trans;
    step_done("rho_e's game", 1);
    int last_lost = -1;
    auto realizable = [&p, &known, &known_env, &last_lost, spec_realizable, &games, &shortcuts](const bdd& env_trans) {
        if (!spec_realizable) return false;
        // No game when the candidate adds no transition from a position of W (it agrees with
        // known_env on W): then W' = W. W' <= W as above; and from every position of W a
        // winning strategy of known's game stays in W (a position it reaches is winning, the
        // condition being prefix-independent), where the two games give the environment the
        // same moves, so it wins the candidate's game too: W <= W'. The initial condition
        // holds on W, so the candidate is realizable; known.x stays a valid warm start (the
        // candidate's X lie below known's: cpre' <= cpre), and known_env becomes the candidate.
        if ((bdd_apply(env_trans, known_env, bddop_diff) & known.winning) == bddfalse) {
            known_env = env_trans;
            ++shortcuts;
            return true;
        }
        ++games;
        p.env_trans = env_trans;
        WarmStart start;
        start.z = known.winning;
        start.x = &known.x;
        // The goal after which the last lost game was found lost goes first: an unrealizable
        // candidate is then mostly found lost with one goal's mu Y fewer (the verdict and
        // every complete game are the same in any goal order).
        start.first_goal = last_lost;
        ReactiveDistances now = reactive_distances(p, start, false, true);
        if (!now.complete) last_lost = now.lost_at_goal;
        if (!now.complete || !p.standard_initial(now.winning)) return false;
        known = std::move(now);
        known_env = env_trans;
        return true;
    };

    // 1. Quantify away whatever variables realizability does not need.
    bdd a = p.env_trans;
    const auto kinds = {std::make_pair(true, true), std::make_pair(false, false), std::make_pair(true, false)};
    for (const auto& [input, primed] : kinds)
        for (const Var& v : vars)
            if (spec.is_input(v.bit) == input && v.primed == primed) {
                const bdd weaker = bdd_exist(a, v.literal());
                if (realizable(weaker)) a = weaker;
            }
    step_done("step 1 (quantify)", vars.size());

    // 2. A CNF of A, by widened smallest counterexamples; clauses grouped by length. A is
    // copied into a LexBdd, whose order is vars' (SLUGS's v_0, v_1, ...): there the smallest
    // assignment of !A is one path, its widening one pass over the levels, and A | cube one
    // recursion (lex_bdd.hpp). The widening drops a literal when the cube without it still
    // misses A, in variable order.
    std::vector<Literals> found;       // in order of finding
    std::vector<int> length_of;        // each one's number of literals
    std::vector<bdd> clause_bdds;      // each one's BDD, for step 3 (only when the spec is realizable)
    LexBdd lex(static_cast<int>(vars.size()));
    std::vector<int> index(static_cast<size_t>(bdd_varnum()), -1);  // BuDDy variable -> v_i
    for (size_t i = 0; i < vars.size(); ++i) index[static_cast<size_t>(vars[i].var())] = static_cast<int>(i);
    int a_lex = lex.from_buddy(a, index);
    while (a_lex != LexBdd::kTrue) {
        const std::vector<signed char> point = lex.smallest_falsifying(a_lex);
        const std::vector<signed char> cube = lex.widen(a_lex, point);  // a subset of !A
        Literals lits(vars.size());  // the clause that excludes the cube: the literal that each value negates
        int length = 0;
        for (size_t i = 0; i < vars.size(); ++i) {
            lits[i] = static_cast<signed char>(cube[i] < 0 ? 0 : cube[i] ? -1 : 1);
            length += cube[i] >= 0;
        }
        if (spec_realizable) clause_bdds.push_back(clause_bdd(lits, vars));
        found.push_back(std::move(lits));
        length_of.push_back(length);
        a_lex = lex.set_on_cube(a_lex, cube, LexBdd::kTrue);  // A |= cube
        lex.collect_if_large({&a_lex});
    }
    step_done("step 2 (CNF)", found.size());

    // 3. Drop clauses, longest first, while the rest keeps the spec realizable: clause k
    // (in this order) goes when the clauses kept so far & all after k are realizable.
    std::vector<Literals> kept_lits;
    if (!spec_realizable) {
        // rho_e itself is lost, so every candidate is and every clause is kept: no game and
        // no conjunction (5,331 clauses on example_outermost_fixed_point_unrealizability).
        kept_lits = std::move(found);
    } else {
        std::vector<size_t> order(found.size());  // longest first, in order of finding within a length
        for (size_t k = 0; k < order.size(); ++k) order[k] = k;
        std::stable_sort(order.begin(), order.end(), [&length_of](size_t x, size_t y) { return length_of[x] > length_of[y]; });
        // after[k]: the conjunction of the clauses after k, built once, back to front (no
        // clause at all when step 1 left A = TRUE).
        std::vector<bdd> after(order.size(), bddtrue);
        for (size_t k = order.size(); k-- > 1;) after[k - 1] = after[k] & clause_bdds[order[k]];
        // The conjunction of every clause not yet dropped, S = kept & clause k & after[k], is
        // the rho_e of the last candidate found realizable, known_env: at first both are A
        // (the clauses' cubes partition !A, so their conjunction is A, the BDD known_env holds
        // since step 1), then a realizable candidate is the next S, and an unrealizable one
        // leaves S as it was. So when the others imply clause k, candidate = S = known_env,
        // and realizable() settles it with no game (its first test: one bdd_apply of two
        // equal BDDs); no separate test for implication is needed.
        bdd kept = bddtrue;
        for (size_t k = 0; k < order.size(); ++k) {
            const bdd candidate = after[k] & kept;
            after[k] = bddfalse;  // each suffix is read once
            const Literals& lits = found[order[k]];
            if (!realizable(candidate)) {
                kept &= clause_bdds[order[k]];
                kept_lits.push_back(lits);
            }
        }
    }

    step_done("step 3 (drop clauses)", kept_lits.size());

    // 4. Shorten each kept clause (SLUGS's rule, including its N and its absent literals).
    // context & rest == context & (rest | literal) iff context & literal & !rest is FALSE:
    // !rest is the cube that falsifies every literal of rest, so the test is whether context
    // has a point under that cube and the literal (LexBdd::satisfiable, a walk). context is
    // P & N, P = `before` (a LexBdd: each committed clause goes in with one recursion), and
    // it is not built: under that partial assignment `at`, N (the clause itself while other
    // clauses remain, else TRUE) is TRUE when literal i is one of the clause's (`at` makes it
    // true) or N is TRUE; otherwise N's only literals that can hold are the ones dropped so
    // far (free in `at`; the committed ones and those after i are falsified), so context has
    // a point iff P has one under `at` and one of them.
    std::sort(kept_lits.begin(), kept_lits.end());
    kept_lits.erase(std::unique(kept_lits.begin(), kept_lits.end()), kept_lits.end());
    std::vector<Literals> shortened;
    int before = LexBdd::kTrue;
    std::vector<signed char> at(vars.size(), -1);
    for (size_t k = 0; k < kept_lits.size(); ++k) {
        const Literals& clause = kept_lits[k];
        const bool n_true = k + 1 == kept_lits.size();
        // The value of v_i that makes its literal true (an absent one counts as !v).
        auto satisfying = [&clause](size_t i) -> signed char { return clause[i] > 0 ? 1 : 0; };
        for (size_t j = 0; j < vars.size(); ++j)
            if (clause[j] != 0) at[j] = static_cast<signed char>(1 - satisfying(j));  // rest: literals after i
        Literals result(vars.size(), 0);
        std::vector<signed char> falsified(vars.size(), -1);  // the cube that falsifies the committed clause
        std::vector<size_t> dropped;  // the clause's literals dropped so far
        for (size_t i = 0; i < vars.size(); ++i) {
            // rest = the committed literals (before i) and the clause's literals after i
            at[i] = satisfying(i);
            bool changes = false;
            if (n_true || clause[i] != 0) {
                changes = lex.satisfiable(before, at);
            } else {
                for (size_t j : dropped) {
                    at[j] = satisfying(j);
                    changes = lex.satisfiable(before, at);
                    at[j] = -1;
                    if (changes) break;
                }
            }
            if (!changes) {
                at[i] = -1;
                if (clause[i] != 0) dropped.push_back(i);
            } else {
                // committed (an absent variable commits !v): falsified in !rest
                at[i] = falsified[i] = static_cast<signed char>(1 - satisfying(i));
                result[i] = clause[i];
            }
        }
        std::fill(at.begin(), at.end(), -1);
        before = lex.set_on_cube(before, falsified, LexBdd::kFalse);  // P &= the committed clause
        lex.collect_if_large({&before});
        shortened.push_back(std::move(result));
    }
    std::sort(shortened.begin(), shortened.end());
    shortened.erase(std::unique(shortened.begin(), shortened.end()), shortened.end());

    step_done("step 4 (shorten)", shortened.size());

    // 5. The report, each line built whole before it is written.
    std::vector<std::string> positive, negative;  // each variable's literal as written
    for (const Var& v : vars) {
        positive.push_back(spec.bit_name(v.bit) + (v.primed ? "' " : " "));
        negative.push_back("!" + positive.back());
    }
    out << "# Simplified safety assumption CNF clauses:\n";
    std::string line;
    for (const Literals& clause : shortened) {
        line.clear();
        for (size_t i = 0; i < vars.size(); ++i)
            if (clause[i] != 0) line += clause[i] < 0 ? negative[i] : positive[i];
        line += '\n';
        out << line;
    }
    out << "# End of list\n";
}

}  // namespace gk
