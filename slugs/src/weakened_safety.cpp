// --computeWeakenedSafetyAssumptions (see weakened_safety.hpp).
#include "weakened_safety.hpp"

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "explicit_util.hpp"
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

/// A clause over the variables: +1 the literal v, -1 the literal !v, 0 absent.
using Literals = std::vector<int>;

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

    // 2. A CNF of A, by widened smallest counterexamples; clauses grouped by length.
    // The smallest assignment of !A fixes v_0, v_1, ... in turn, each to 0 when some state
    // of !A agrees with the values so far and v = 0 (A reaches FALSE under them), else to 1;
    // a literal is dropped when the cube without it still misses A (A does not reach TRUE).
    // Both are walks over A's nodes (PartialAssignment), the same sets as the BDD
    // operations c & !v and (exists v. c) & A.
    std::map<int, std::vector<std::pair<Literals, bdd>>> by_length;
    PartialAssignment cube;
    // The previous smallest assignment. A only grows, so while the new one agrees with it on
    // v_0 .. v_{i-1}, a v_i that was 1 there is 1 again with no walk: no state of the smaller
    // !A has that prefix and v_i = 0 when none of the larger one had.
    std::vector<int> previous;
    while (a != bddtrue) {
        std::vector<int> value(vars.size());
        bool same_prefix = !previous.empty();
        // Each question extends the assignment of the last one answered "yes" (v = 0 stays)
        // or of the one before it (v = 1 instead), so the nodes found unable to reach FALSE
        // under an accepted assignment are skipped for the rest of the search.
        cube.begin_sequence();
        for (size_t i = 0; i < vars.size(); ++i) {
            if (same_prefix && previous[i] == 1) {
                value[i] = 1;
            } else {
                cube.set(vars[i].var(), 0);
                value[i] = cube.reaches(a, 0) ? 0 : 1;
                if (value[i] == 0) cube.keep_marks();
                same_prefix = same_prefix && value[i] == previous[i];
            }
            cube.set(vars[i].var(), value[i]);
        }
        cube.end_sequence();
        previous = value;
        Literals lits;  // the clause that excludes the widened cube (a subset of !A)
        int length = 0;
        for (size_t i = 0; i < vars.size(); ++i) {
            cube.clear(vars[i].var());
            if (!cube.reaches(a, 1)) {
                lits.push_back(0);
            } else {
                cube.set(vars[i].var(), value[i]);
                lits.push_back(value[i] ? -1 : 1);  // the clause !c has the literal that c negates
                ++length;
            }
        }
        for (const Var& v : vars) cube.clear(v.var());
        std::vector<int> cube_vars;
        std::vector<bool> cube_values;
        for (size_t i = 0; i < vars.size(); ++i)
            if (lits[i] != 0) cube_vars.push_back(vars[i].var()), cube_values.push_back(value[i] != 0);
        // Only step 3 reads the clause's BDD, and only when the spec is realizable.
        by_length[length].push_back({lits, spec_realizable ? clause_bdd(lits, vars) : bddfalse});
        a |= cube_of(cube_vars, cube_values);  // the widened cube, !clause
    }
    size_t clauses = 0;
    for (const auto& group : by_length) clauses += group.second.size();
    step_done("step 2 (CNF)", clauses);

    // 3. Drop clauses, longest first, while the rest keeps the spec realizable: clause k
    // (in this order) goes when the clauses kept so far & all after k are realizable.
    std::vector<const std::pair<Literals, bdd>*> order;
    for (auto group = by_length.rbegin(); group != by_length.rend(); ++group)
        for (const auto& clause : group->second) order.push_back(&clause);
    std::set<Literals> kept_lits;
    if (!spec_realizable) {
        // rho_e itself is lost, so every candidate is and every clause is kept: no game and
        // no conjunction (5,331 clauses on example_outermost_fixed_point_unrealizability).
        for (const auto* clause : order) kept_lits.insert(clause->first);
    } else {
        // after[k]: the conjunction of the clauses after k, built once, back to front (no
        // clause at all when step 1 left A = TRUE).
        std::vector<bdd> after(order.size(), bddtrue);
        for (size_t k = order.size(); k-- > 1;) after[k - 1] = after[k] & order[k]->second;
        // The conjunction of every clause not yet dropped, S = kept & clause k & after[k], is
        // realizable (it is A at first, and then the last candidate found realizable), and
        // `known` holds its game. So when the others imply clause k (candidate & !clause k
        // is FALSE: candidate misses the cube that falsifies the clause, a walk), candidate
        // = S is realizable with no game to solve, and clause k goes.
        bdd kept = bddtrue;
        PartialAssignment outside;  // the cube !clause k
        for (size_t k = 0; k < order.size(); ++k) {
            const bdd candidate = after[k] & kept;
            after[k] = bddfalse;  // each suffix is read once
            const Literals& lits = order[k]->first;
            for (size_t i = 0; i < vars.size(); ++i)
                if (lits[i] != 0) outside.set(vars[i].var(), lits[i] > 0 ? 0 : 1);
            const bool implied = !outside.reaches(candidate, 1);
            for (const Var& v : vars) outside.clear(v.var());
            if (implied) continue;
            if (!realizable(candidate)) {
                kept &= order[k]->second;
                kept_lits.insert(order[k]->first);
            }
        }
    }

    step_done("step 3 (drop clauses)", kept_lits.size());

    // 4. Shorten each kept clause (SLUGS's rule, including its N and its absent literals).
    // context & rest == context & (rest | literal) iff context & literal & !rest is FALSE:
    // !rest is the cube that falsifies every literal of rest, so the test is whether context
    // reaches TRUE under that cube and the literal (a walk, PartialAssignment). context is
    // P & N, P = `before`, and it is not built: under that partial assignment `at`, N (the
    // clause itself while other clauses remain, else TRUE) is TRUE when literal i is one of
    // the clause's (`at` makes it true) or N is TRUE; otherwise N's only literals that can
    // hold are the ones dropped so far (free in `at`; the committed ones and those after i
    // are falsified), so context reaches TRUE iff P does under `at` and one of them.
    std::set<Literals> shortened;
    bdd before = bddtrue;
    PartialAssignment at;
    while (!kept_lits.empty()) {
        const Literals clause = *kept_lits.begin();
        kept_lits.erase(kept_lits.begin());
        const bool n_true = kept_lits.empty();
        // The value of vars[i] that makes its literal true (an absent one counts as !v).
        auto satisfying = [&clause](size_t i) { return clause[i] > 0 ? 1 : 0; };
        for (size_t j = 0; j < vars.size(); ++j)
            if (clause[j] != 0) at.set(vars[j].var(), 1 - satisfying(j));  // rest: literals after i
        Literals result, committed(vars.size(), 0);
        std::vector<size_t> dropped;  // the clause's literals dropped so far
        for (size_t i = 0; i < vars.size(); ++i) {
            // rest = the committed literals (before i) and the clause's literals after i
            at.set(vars[i].var(), satisfying(i));
            bool changes = false;
            if (n_true || clause[i] != 0) {
                changes = at.reaches(before, 1);
            } else {
                for (size_t j : dropped) {
                    at.set(vars[j].var(), satisfying(j));
                    changes = at.reaches(before, 1);
                    at.clear(vars[j].var());
                    if (changes) break;
                }
            }
            if (!changes) {
                result.push_back(0);
                at.clear(vars[i].var());
                if (clause[i] != 0) dropped.push_back(i);
            } else {
                committed[i] = clause[i] != 0 ? clause[i] : -1;  // an absent variable commits !v
                result.push_back(clause[i]);
                at.set(vars[i].var(), 1 - satisfying(i));  // committed: falsified in !rest
            }
        }
        for (const Var& v : vars) at.clear(v.var());
        before &= clause_bdd(committed, vars);
        shortened.insert(result);
    }

    step_done("step 4 (shorten)", shortened.size());

    // 5. The report.
    out << "# Simplified safety assumption CNF clauses:\n";
    for (const Literals& clause : shortened) {
        for (size_t i = 0; i < vars.size(); ++i) {
            if (clause[i] == 0) continue;
            if (clause[i] < 0) out << "!";
            out << spec.bit_name(vars[i].bit) << (vars[i].primed ? "' " : " ");
        }
        out << "\n";
    }
    out << "# End of list\n";
}

}  // namespace gk
