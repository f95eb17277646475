// Analysis of the initial positions (see initial_positions.hpp).
#include "initial_positions.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "explicit_util.hpp"

namespace gk {

bdd formula_bdd(const Spec& spec, int root) { return translate_nodes(spec, static_cast<size_t>(root) + 1)[root]; }

namespace {

/// Minterms of f over `bits` counted bits, as CUDD does: the fraction of all assignments
/// satisfying f, times 2^bits.
double count(const bdd& f, int bits) {
    return bdd_satcount(f) / std::pow(2.0, bdd_varnum()) * std::pow(2.0, bits);
}

/// An integer variable of SLUGS's structured compiler: bits `x@0.min.max`, `x@1`, ...
struct Group { int min_value = 0; std::vector<int> bits; };

void print_cubes(const Game& g, const bdd& set, const bdd& care, std::ostream& out) {
    if (bdd_imp(care, set) == bddtrue) {
        out << "- TRUE\n";
        return;
    }
    if ((set & care) == bddfalse) {
        out << "--(none)\n";
        return;
    }
    const int nbits = g.spec.num_bits();
    std::map<std::string, Group> groups;
    std::vector<bool> grouped(nbits, false);
    for (int b = 0; b < nbits; ++b) {
        const std::string& name = g.spec.bit_name(b);
        const size_t at = name.find('@');
        if (at == std::string::npos || at + 1 >= name.size()) continue;
        grouped[b] = true;
        Group& gr = groups[name.substr(0, at)];
        if (name.compare(at + 1, 2, "0.") == 0) {
            std::istringstream is(name.substr(at + 3));
            is >> gr.min_value;
        }
        gr.bits.push_back(b);
    }
    const bdd allowed = set | !care;  // a cube may stray outside the care set
    std::vector<int> vars(nbits);
    for (int b = 0; b < nbits; ++b) vars[b] = cur_var(b);
    bdd remaining = set & care;
    std::set<std::string> printed;
    while (printed.size() < 7 && remaining != bddfalse) {
        const std::vector<bool> m = smallest_assignment(remaining, vars);
        std::vector<int> lit(nbits);  // -1: 0, 1: 1, 0: free
        for (int b = 0; b < nbits; ++b) lit[b] = m[b] ? 1 : -1;
        bdd cube = cube_of(vars, m);
        for (int b = 0; b < nbits; ++b) {
            const bdd wider = bdd_exist(cube, bdd_ithvar(vars[b]));
            if (bdd_imp(wider, allowed) == bddtrue) cube = wider, lit[b] = 0;
        }
        remaining &= !cube;
        std::ostringstream line;
        line << " -";
        for (int b = 0; b < nbits; ++b)
            if (!grouped[b] && lit[b]) line << (lit[b] < 0 ? " !" : " ") << g.spec.bit_name(b);
        for (const auto& kv : groups) {
            bool fixed = false;
            int value = kv.second.min_value, weight = 1;
            for (int b : kv.second.bits) {
                fixed |= lit[b] != 0;
                if (lit[b] > 0) value += weight;
                weight *= 2;
            }
            if (fixed) line << " " << kv.first << "=" << value;
        }
        line << "\n";
        if (printed.insert(line.str()).second) out << line.str();
    }
}

}  // namespace

void analyze_initial_positions(const Game& g, const bdd& w, bool reachable, std::ostream& out) {
    bdd limits = bddtrue;
    for (int root : g.spec.variable_limits) limits &= formula_bdd(g.spec, root);
    if (reachable) {
        const bdd moves = g.env_trans() & g.sys_trans;  // rho_e as one BDD: this analysis only
        bdd reach = g.env_init & g.sys_init, before = bddfalse;
        while (reach != before) {
            before = reach;
            reach |= g.unprime(bdd_appex(reach, moves, bddop_and, g.cube_cur));
        }
        limits &= reach;
    }
    const int n = g.spec.num_bits();
    const bdd& ie = g.env_init;
    const bdd& is = g.sys_init;
    auto line = [&](const char* what, double a, double b) { out << what << a << " out of " << b << "\n"; };
    line("Number of winning positions: ", count(w & limits, n), count(limits, n));
    line("Number of winning positions satisfying the initialization assumptions: ", count(ie & w & limits, n), count(ie & limits, n));
    line("Number of winning positions satisfying the initialization guarantees: ", count(is & w & limits, n), count(is & limits, n));
    line("Number of winning positions satisfying the initialization assumptions and guarantees: ",
         count(ie & is & w & limits, n), count(ie & is & limits, n));
    const bdd inputs = bdd_exist(limits, g.cube_cur_out);
    const double n_inputs = count(inputs, g.n_in);
    line("Number of initial input assignments that are allowed for the environment: ", count(ie & inputs, g.n_in), n_inputs);
    line("Number of initial input assignments that force the system to move to a losing position: ",
         count(ie & limits & (!bdd_exist(w & is, g.cube_cur_out)), g.n_in), n_inputs);
    const struct { const char* title; bdd set; } parts[] = {
        {"winning positions", w},
        {"non-winning positions", (!w)},
        {"winning positions satisfying the initialization assumptions", w & ie},
        {"non-winning positions satisfying the initialization assumptions", (!w) & ie},
        {"winning positions satisfying the initialization guarantees", w & is},
        {"non-winning positions satisfying the initialization guarantees", (!w) & is},
        {"winning positions satisfying the initialization assumptions & guarantees", w & ie & is},
        {"non-winning positions satisfying the initialization assumptions & guarantees", (!w) & ie & is},
    };
    for (const auto& p : parts) {
        out << "\nSome cubes of " << p.title << ": \n";
        print_cubes(g, p.set, limits, out);
    }
    out << "\nSome positions from which the environment player cannot prevent to violate some safety assumptions:\n";
    print_cubes(g, w & (!g.exists_env(bddtrue)), limits, out);
}

}  // namespace gk
