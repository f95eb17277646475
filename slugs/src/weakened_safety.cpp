// --computeWeakenedSafetyAssumptions (see weakened_safety.hpp).
#include "weakened_safety.hpp"

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "plain_game.hpp"

namespace gk {
namespace {

/// One of SLUGS's variables: a bit, unprimed or primed.
struct Var {
    int bit;
    bool primed;
    bdd literal() const { return bdd_ithvar(primed ? next_var(bit) : cur_var(bit)); }
};

/// A clause over the variables: +1 the literal v, -1 the literal !v, 0 absent.
using Literals = std::vector<int>;

bdd clause_bdd(const Literals& c, const std::vector<Var>& vars) {
    bdd f = bddfalse;
    for (size_t i = 0; i < vars.size(); ++i)
        if (c[i] != 0) f |= c[i] > 0 ? vars[i].literal() : !vars[i].literal();
    return f;
}

}  // namespace

void compute_weakened_safety(Game& g, std::ostream& out) {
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
    auto realizable = [&p, &known, spec_realizable](const bdd& env_trans) {
        if (!spec_realizable) return false;
        p.env_trans = env_trans;
        WarmStart start;
        start.z = known.winning;
        start.x = &known.x;
        ReactiveDistances now = reactive_distances(p, start, false, true);
        if (!now.complete || !p.standard_initial(now.winning)) return false;
        known = std::move(now);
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

    // 2. A CNF of A, by widened smallest counterexamples; clauses grouped by length.
    std::map<int, std::vector<std::pair<Literals, bdd>>> by_length;
    while (a != bddtrue) {
        bdd c = !a;
        for (const Var& v : vars) {
            const bdd zero = c & !v.literal();
            c = zero == bddfalse ? c & v.literal() : zero;
        }
        Literals lits;
        int length = 0;
        for (const Var& v : vars) {
            const bdd wider = bdd_exist(c, v.literal());
            if ((wider & a) == bddfalse) {
                lits.push_back(0);
                c = wider;
            } else {
                lits.push_back((c & v.literal()) == bddfalse ? 1 : -1);
                ++length;
            }
        }
        by_length[length].push_back({lits, !c});
        a |= c;
    }

    // 3. Drop clauses, longest first, while the rest keeps the spec realizable: clause k
    // (in this order) goes when the clauses kept so far & all after k are realizable.
    std::vector<const std::pair<Literals, bdd>*> order;
    for (auto group = by_length.rbegin(); group != by_length.rend(); ++group)
        for (const auto& clause : group->second) order.push_back(&clause);
    std::vector<bdd> after(order.size() + 1, bddtrue);  // after[k]: the clauses after k
    for (size_t k = order.size(); k-- > 1;) after[k - 1] = after[k] & order[k]->second;
    bdd kept = bddtrue;
    std::set<Literals> kept_lits;
    for (size_t k = 0; k < order.size(); ++k) {
        const bdd candidate = after[k] & kept;
        after[k] = bddfalse;  // each suffix is read once
        if (!realizable(candidate)) {
            kept &= order[k]->second;
            kept_lits.insert(order[k]->first);
        }
    }

    // 4. Shorten each kept clause (SLUGS's rule, including its N and its absent literals).
    std::set<Literals> shortened;
    bdd before = bddtrue;
    while (!kept_lits.empty()) {
        const Literals clause = *kept_lits.begin();
        kept_lits.erase(kept_lits.begin());
        const bdd others = kept_lits.empty() ? bddtrue : clause_bdd(clause, vars);
        Literals result;
        bdd committed = bddfalse;
        for (size_t i = 0; i < vars.size(); ++i) {
            bdd rest = committed;
            for (size_t j = i + 1; j < vars.size(); ++j)
                if (clause[j] != 0) rest |= clause[j] > 0 ? vars[j].literal() : !vars[j].literal();
            const bdd literal = clause[i] > 0 ? vars[i].literal() : !vars[i].literal();
            const bdd context = before & others;
            if ((context & rest) == (context & (rest | literal))) {
                result.push_back(0);
            } else {
                committed |= literal;
                result.push_back(clause[i]);
            }
        }
        before &= committed;
        shortened.insert(result);
    }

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
