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

void compute_weakened_safety(const Game& g, std::ostream& out) {
    PlainGame p(g);
    const Spec& spec = g.spec;
    std::vector<Var> vars;
    for (int bit : spec.declaration_order) vars.push_back({bit, false}), vars.push_back({bit, true});
    auto realizable = [&p](const bdd& env_trans) {
        p.env_trans = env_trans;
        return p.standard_initial(p.winning());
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

    // 3. Drop clauses, longest first, while the rest keeps the spec realizable.
    bdd kept = bddtrue;
    std::set<Literals> kept_lits;
    for (auto group = by_length.rbegin(); group != by_length.rend(); ++group) {
        for (size_t k = 0; k < group->second.size(); ++k) {
            bdd rest = bddtrue;
            for (size_t l = k + 1; l < group->second.size(); ++l) rest &= group->second[l].second;
            for (auto later = std::next(group); later != by_length.rend(); ++later)
                for (const auto& clause : later->second) rest &= clause.second;
            if (!realizable(rest & kept)) {
                kept &= group->second[k].second;
                kept_lits.insert(group->second[k].first);
            }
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
