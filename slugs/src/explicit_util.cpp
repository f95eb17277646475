// Order-independent enumeration of assignments (see explicit_util.hpp).
#include "explicit_util.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace gk {

bdd cube_of(const std::vector<int>& vars, const std::vector<bool>& values) {
    // Conjoined from the deepest level up, each literal's conjunction only puts one node on
    // top of the cube so far; in another order each one rebuilds the part of the cube below
    // its variable (up to n^2/2 new nodes; on networks.slugsin's permissive strategy, one
    // cube per state, that was most of the extraction's time once sifting had changed the
    // order). The same BDD either way.
    std::vector<std::pair<int, size_t>> by_level(vars.size());
    for (size_t k = 0; k < vars.size(); ++k) by_level[k] = {bdd_var2level(vars[k]), k};
    std::sort(by_level.begin(), by_level.end(), std::greater<>());
    bdd c = bddtrue;
    for (const auto& [level, k] : by_level) c &= values[k] ? bdd_ithvar(vars[k]) : bdd_nithvar(vars[k]);
    return c;
}

namespace {

void enumerate(const bdd& f, const std::vector<int>& vars, size_t depth, std::vector<bool>& cur,
               const std::function<void(const std::vector<bool>&)>& visit) {
    if (f == bddfalse) return;
    if (depth == vars.size()) {
        visit(cur);
        return;
    }
    for (int v = 0; v < 2; ++v) {
        cur[depth] = v != 0;
        bdd sub = bdd_restrict(f, v ? bdd_ithvar(vars[depth]) : bdd_nithvar(vars[depth]));
        enumerate(sub, vars, depth + 1, cur, visit);
    }
}

void enumerate_cofactors(const bdd& f, const std::vector<int>& vars, size_t depth, std::vector<bool>& cur,
                         const std::function<void(const std::vector<bool>&, const bdd&)>& visit) {
    if (f == bddfalse) return;
    if (depth == vars.size()) {
        visit(cur, f);
        return;
    }
    for (int v = 0; v < 2; ++v) {
        cur[depth] = v != 0;
        enumerate_cofactors(bdd_restrict(f, v ? bdd_ithvar(vars[depth]) : bdd_nithvar(vars[depth])), vars, depth + 1,
                            cur, visit);
    }
}

}  // namespace

void for_each_cofactor(const bdd& f, const std::vector<int>& vars,
                       const std::function<void(const std::vector<bool>&, const bdd&)>& visit) {
    std::vector<bool> cur(vars.size(), false);
    enumerate_cofactors(f, vars, 0, cur, visit);
}

NodeWalker::NodeWalker() : value_(static_cast<size_t>(bdd_varnum()), -1) {}

bool NodeWalker::holds(const bdd& f, bool& known) const {
    // BuDDy's node 0 is FALSE and node 1 TRUE; every other node has a variable and two arcs.
    BDD r = f.id();
    known = true;
    while (r > 1) {
        const signed char v = value_[static_cast<size_t>(bdd_var(r))];
        if (v < 0) {
            known = false;
            return false;
        }
        r = v ? bdd_high(r) : bdd_low(r);
    }
    return r == 1;
}

bool NodeWalker::smallest(const bdd& f, const std::vector<int>& vars, std::vector<bool>& out) const {
    for (size_t k = 1; k < vars.size(); ++k)
        if (bdd_var2level(vars[k - 1]) >= bdd_var2level(vars[k])) return false;
    out.assign(vars.size(), false);
    BDD r = f.id();
    size_t k = 0;  // vars[0..k) are decided (those skipped by the path are free: 0)
    while (r > 1) {
        const int var = bdd_var(r);
        while (k < vars.size() && vars[k] != var) ++k;
        if (k == vars.size()) return false;  // f reads a variable outside `vars`
        const BDD low = bdd_low(r);
        if (low != 0) {
            r = low;
        } else {
            out[k] = true;
            r = bdd_high(r);
        }
        ++k;
    }
    return r == 1;
}

namespace {

/// The walk of walk_assignments from node `r` with vars[0..k) decided.
struct AssignmentWalk {
    const std::vector<int>& pos;  // per BDD variable: its index in vars
    size_t n, n_all;
    std::vector<bool>& cur;
    const std::function<void(const std::vector<bool>&)>& visit;

    int at(BDD r) const { return r > 1 ? pos[static_cast<size_t>(bdd_var(r))] : static_cast<int>(n); }

    void run(BDD r, size_t k) {
        if (r == 0) return;
        if (k == n_all) {
            // the smallest completion: the else-branch whenever it is not FALSE, free bits 0
            for (size_t t = k; t < n; ++t) cur[t] = false;
            while (r > 1) {
                const size_t p = static_cast<size_t>(at(r));
                const BDD low = bdd_low(r);
                if (low != 0) r = low;
                else {
                    cur[p] = true;
                    r = bdd_high(r);
                }
            }
            visit(cur);
            return;
        }
        if (static_cast<size_t>(at(r)) > k) {  // vars[k] is free in this branch
            cur[k] = false;
            run(r, k + 1);
            cur[k] = true;
            run(r, k + 1);
        } else {
            const BDD high = bdd_high(r);
            cur[k] = false;
            run(bdd_low(r), k + 1);
            cur[k] = true;
            run(high, k + 1);
        }
    }
};

}  // namespace

bool walk_assignments(const bdd& f, const std::vector<int>& vars, size_t n_all,
                      const std::function<void(const std::vector<bool>&)>& visit) {
    for (size_t k = 1; k < vars.size(); ++k)
        if (bdd_var2level(vars[k - 1]) >= bdd_var2level(vars[k])) return false;
    std::vector<int> pos(static_cast<size_t>(bdd_varnum()), -1);
    for (size_t k = 0; k < vars.size(); ++k) pos[static_cast<size_t>(vars[k])] = static_cast<int>(k);
    const bdd support = bdd_support(f);
    int* support_vars = nullptr;
    int n_support = 0;
    bdd_scanset(support, support_vars, n_support);
    bool inside = true;
    for (int t = 0; t < n_support; ++t) inside = inside && pos[static_cast<size_t>(support_vars[t])] >= 0;
    free(support_vars);
    if (!inside) return false;
    std::vector<bool> cur(vars.size(), false);
    AssignmentWalk walk{pos, vars.size(), n_all, cur, visit};
    walk.run(f.id(), 0);
    return true;
}

namespace {

/// The paths of a BDD to TRUE as 64-bit keys: bit (n-1-k) holds vars[k], so that the keys'
/// numeric order is the lexicographic order of the assignments.
struct PathCollector {
    const std::vector<int>& pos;  // per BDD variable: its index k in vars, or -1
    size_t n;
    std::vector<uint64_t>& keys;
    bool inside = true;           // false once a node reads a variable outside vars

    void run(int r, uint64_t key, uint64_t assigned) {
        if (!inside || r == 0) return;
        if (r == 1) {
            // every way of filling in the variables this path skips
            const uint64_t all = n == 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1;
            const uint64_t free = all & ~assigned;
            for (uint64_t sub = free;; sub = (sub - 1) & free) {
                keys.push_back(key | sub);
                if (sub == 0) break;
            }
            return;
        }
        const int var = bdd_var(r);
        const int k = var < static_cast<int>(pos.size()) ? pos[static_cast<size_t>(var)] : -1;
        if (k < 0) {
            inside = false;
            return;
        }
        const uint64_t bit = uint64_t{1} << (n - 1 - static_cast<size_t>(k));
        run(bdd_low(r), key, assigned | bit);
        run(bdd_high(r), key | bit, assigned | bit);
    }
};

}  // namespace

bool sorted_assignments(const bdd& f, const std::vector<int>& vars,
                        const std::function<void(const std::vector<bool>&)>& visit) {
    const size_t n = vars.size();
    if (n == 0 || n > 64) return false;
    std::vector<int> pos(static_cast<size_t>(bdd_varnum()), -1);
    for (size_t k = 0; k < n; ++k) pos[static_cast<size_t>(vars[k])] = static_cast<int>(k);
    std::vector<uint64_t> keys;
    PathCollector paths{pos, n, keys};
    paths.run(f.id(), 0, 0);
    if (!paths.inside) return false;
    std::sort(keys.begin(), keys.end());
    std::vector<bool> cur(n);
    for (uint64_t key : keys) {
        for (size_t k = 0; k < n; ++k) cur[k] = (key >> (n - 1 - k)) & 1;
        visit(cur);
    }
    return true;
}

void for_each_assignment(const bdd& f, const std::vector<int>& vars,
                         const std::function<void(const std::vector<bool>&)>& visit) {
    std::vector<bool> cur(vars.size(), false);
    enumerate(f, vars, 0, cur, visit);
}

std::vector<bool> smallest_assignment(const bdd& f, const std::vector<int>& vars) {
    std::vector<bool> out(vars.size(), false);
    bdd g = f;
    for (size_t k = 0; k < vars.size(); ++k) {
        bdd zero = bdd_restrict(g, bdd_nithvar(vars[k]));
        if (zero != bddfalse) {
            g = zero;
        } else {
            out[k] = true;
            g = bdd_restrict(g, bdd_ithvar(vars[k]));
        }
    }
    return out;
}

std::string json_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return out;
}

}  // namespace gk
