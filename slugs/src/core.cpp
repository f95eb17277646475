// Spec debugging: minimal unrealizable cores, vacuity and well-separation (see core.hpp).
//
// Monotonicity, on which every shortcut below rests: with the assumptions fixed, dropping a
// guarantee (a SYS_INIT, SYS_TRANS or SYS_LIVENESS line) can only enlarge the system's
// winning region W, and W(S) is a fixpoint of the operator of S. Hence for guarantee sets
// T <= S <= U:  W(U) <= W(S) <= W(T), and
//   - "contained sets" (Firman, Maoz, Ringert, Acta Informatica 2020): T unrealizable
//     implies S unrealizable; U realizable implies S realizable;
//   - the nu Z iteration of S may start from any Z iterate of a T <= S (each is >= W(T)),
//     and every mu Y layer of S may start from W(U) of a completed U >= S, which lies below
//     the least fixpoint at every Z >= W(S) (fixpoint reuse).
// The core search is QuickXplain (Junker, AAAI 2004) over the guarantee groups with this
// cached oracle. Vacuity (no play satisfies the assumptions) and well-separation (the system,
// keeping its safety guarantees, cannot force a violation of the assumptions; Maoz and
// Ringert, FSE 2016) are one fixpoint each.
#include "core.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "diagnostics.hpp"
#include "explicit_util.hpp"
#include "game.hpp"
#include "gr1.hpp"
#include "parser.hpp"
#include "resources.hpp"

namespace gk {
namespace {

const char* const kSectionNames[NUM_FORMULA_SECTIONS] = {"ENV_INIT", "SYS_INIT", "ENV_TRANS",
                                                         "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS"};

bool g_verbose = false;

/// The group of each formula line (-1: always in force), read from a GROUPS file.
struct Grouping {
    std::vector<std::vector<int>> of;  ///< of[section][line]
    int n_groups = 0;                  ///< group ids are 0 .. n_groups-1
    std::vector<bool> assumption;      ///< per group: its lines are in ENV_* sections
};

Grouping read_groups(const std::string& path, const Spec& s) {
    Grouping gr;
    gr.of.resize(NUM_FORMULA_SECTIONS);
    for (int sec = 0; sec < NUM_FORMULA_SECTIONS; ++sec) gr.of[sec].assign(s.formulas[sec].size(), -1);
    std::ifstream in(path);
    if (!in) throw SpecError(path + ": error: cannot read the clause groups");
    std::string line;
    int lineno = 0;
    std::map<int, int> side;  // group -> 1 env, 2 sys
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        std::string name;
        long index = -1, group = -1;
        if (!(ls >> name >> index >> group) || group < 0 || group > 1000000)
            throw located_error(path, lineno, "expected 'SECTION INDEX GROUP'");
        int sec = -1;
        for (int k = 0; k < NUM_FORMULA_SECTIONS; ++k)
            if (name == kSectionNames[k]) sec = k;
        if (sec < 0) throw located_error(path, lineno, "unknown section '" + name + "'");
        if (index < 0 || index >= static_cast<long>(s.formulas[sec].size()))
            throw located_error(path, lineno, "section " + name + " has no formula line " + std::to_string(index));
        const int sd = sec == ENV_INIT || sec == ENV_TRANS || sec == ENV_LIVENESS ? 1 : 2;
        if (side.count(group) && side[group] != sd)
            throw located_error(path, lineno, "group " + std::to_string(group) + " mixes assumptions and guarantees");
        side[group] = sd;
        gr.of[sec][index] = static_cast<int>(group);
        gr.n_groups = std::max(gr.n_groups, static_cast<int>(group) + 1);
    }
    gr.assumption.assign(gr.n_groups, false);
    for (auto& kv : side) gr.assumption[kv.first] = kv.second == 1;
    return gr;
}

using Set = std::vector<bool>;  // over group ids

/// QuickXplain (Junker, AAAI 2004): a minimal subset D of the groups `c` such that
/// `conflicts(base + D)`, for a monotone predicate `conflicts` on sets of `n_groups` groups.
/// Preconditions: `c` is not empty, `conflicts(base + c)` holds. `delta_nonempty` says that
/// `base` grew since the caller's last test, so `conflicts(base)` is tested first (when it
/// holds, D is empty). Halves `c`, finds the part of the second half needed with the first
/// half in the base, then the part of the first half needed with that.
template <class Conflicts>
Set quick_xplain(const Set& base, const std::vector<int>& c, bool delta_nonempty, int n_groups,
                 const Conflicts& conflicts) {
    if (delta_nonempty && conflicts(base)) return Set(n_groups, false);
    if (c.size() == 1) {
        Set one(n_groups, false);
        one[c[0]] = true;
        return one;
    }
    std::vector<int> c1(c.begin(), c.begin() + c.size() / 2), c2(c.begin() + c.size() / 2, c.end());
    Set b1 = base;
    for (int k : c1) b1[k] = true;
    Set d2 = quick_xplain(b1, c2, !c1.empty(), n_groups, conflicts);
    Set b2 = base;
    bool d2_nonempty = false;
    for (size_t k = 0; k < d2.size(); ++k)
        if (d2[k]) b2[k] = true, d2_nonempty = true;
    Set d1 = quick_xplain(b2, c1, d2_nonempty, n_groups, conflicts);
    for (size_t k = 0; k < d1.size(); ++k) d1[k] = d1[k] || d2[k];
    return d1;
}

bool subset(const Set& a, const Set& b) {
    for (size_t k = 0; k < a.size(); ++k)
        if (a[k] && !b[k]) return false;
    return true;
}

std::string show(const Set& s) {
    std::string out;
    for (size_t k = 0; k < s.size(); ++k)
        if (s[k]) out += (out.empty() ? "" : " ") + std::to_string(k);
    return out;
}

/// Result of one realizability check of a sub-specification.
struct Check {
    Set groups;
    bool realizable = false;
    bool complete = false;  ///< z is the winning region, else a Z iterate (an upper bound)
    bdd z;
};

class CoreSearch {
public:
    CoreSearch(Game& g, const std::vector<std::vector<bdd>>& lines, const Grouping& gr)
        : g_(g), lines_(lines), gr_(gr), liveness_(gr.n_groups, false) {
        for (int grp : gr.of[SYS_LIVENESS])
            if (grp >= 0) liveness_[grp] = true;
    }

    /// Records a verdict computed elsewhere (the whole spec, by solve_gr1).
    void seed(const Set& s, bool realizable, bool complete, const bdd& z) {
        cache_.push_back(Check{s, realizable, complete, z});
    }

    /// Is the spec with the guarantee groups `s` (and every assumption) unrealizable?
    bool unrealizable(const Set& s) { return !check(s).realizable; }

    long solved = 0, bounded = 0, shortcuts = 0, cpre = 0;  ///< bounded: solves started from a known Z or Y bound
    long completed = 0, floored = 0;  ///< unrealizable checks run on to their fixpoint; solves started from a Y floor
    /// Run an unrealizable superset's check on to its fixpoint when that gives a later check
    /// its Y floor (off: `--baselineCore`, for measuring what it saves).
    bool complete_for_floors = true;

    /// QuickXplain: a minimal set of the guarantee groups `c` that is unrealizable together
    /// with `base` (which must be realizable on its own, and `base + c` unrealizable).
    Set quickxplain(const Set& base, const std::vector<int>& c, bool delta_nonempty) {
        return quick_xplain(base, c, delta_nonempty, gr_.n_groups,
                            [this](const Set& s) { return unrealizable(s); });
    }

    /// The minimal core from a guess `guess` of it (the groups of a known core of a similar
    /// spec): one check of the guess; when it is unrealizable, deletion (Junker's linear
    /// variant of QuickXplain): for each group c of the guess in the order `order`, drop c
    /// while the rest stays unrealizable. Minimal by monotonicity: when c was kept, the set
    /// then in force without c was realizable, and the final set without c is a subset of it.
    /// A right guess costs 1 + |guess| checks. When the guess is realizable, the cache holds it
    /// (every subset of it is then decided at once) and QuickXplain runs over `order`.
    /// `outcome` says which case it was: "hit" (the guess was the core), "shrunk" (an
    /// unrealizable guess with groups to spare) or "missed" (the guess was realizable).
    Set from_guess(const Set& guess, const std::vector<int>& order, std::string& outcome) {
        Set none(gr_.n_groups, false);
        if (!unrealizable(guess)) {
            outcome = "missed";
            return quickxplain(none, order, false);
        }
        Set s = guess;
        outcome = "hit";
        for (int c : order) {
            if (!s[c]) continue;
            Set t = s;
            t[c] = false;
            if (unrealizable(t)) s = t, outcome = "shrunk";
        }
        return s;
    }

private:
    Game& g_;
    const std::vector<std::vector<bdd>>& lines_;
    const Grouping& gr_;
    Set liveness_;  ///< the groups with a SYS_LIVENESS line
    std::vector<Check> cache_;

    /// Do `a` and `b` have the same system goals?
    bool same_goals(const Set& a, const Set& b) const {
        for (size_t k = 0; k < a.size(); ++k)
            if (liveness_[k] && a[k] != b[k]) return false;
        return true;
    }

    /// The guarantees of the groups `s` plus the ungrouped SYS lines.
    Guarantees guarantees(const Set& s) const {
        Guarantees p{bddtrue, bddtrue, {}};
        for (size_t k = 0; k < lines_[SYS_INIT].size(); ++k) {
            int grp = gr_.of[SYS_INIT][k];
            if (grp < 0 || s[grp]) p.init &= lines_[SYS_INIT][k];
        }
        for (size_t k = 0; k < lines_[SYS_TRANS].size(); ++k) {
            int grp = gr_.of[SYS_TRANS][k];
            if (grp < 0 || s[grp]) p.trans &= lines_[SYS_TRANS][k];
        }
        for (size_t k = 0; k < lines_[SYS_LIVENESS].size(); ++k) {
            int grp = gr_.of[SYS_LIVENESS][k];
            if (grp < 0 || s[grp]) p.goals.push_back(lines_[SYS_LIVENESS][k]);
        }
        if (p.goals.empty()) p.goals.push_back(bddtrue);
        return p;
    }

    static size_t count(const Set& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), true)); }

    const Check& check(const Set& s) {
        bdd z = bddtrue, floor = bddfalse;
        long closest = -1;  // the unrealizable superset with the fewest groups
        for (size_t k = 0; k < cache_.size(); ++k) {
            const Check& c = cache_[k];
            if (c.groups == s) return c;
            const bool below = subset(c.groups, s), above = subset(s, c.groups);
            if (below && !c.realizable) return remember(s, false, c.z);  // W(s) <= W(c) <= c.z
            if (above && c.realizable) return remember(s, true, bddtrue);
            if (below) z &= c.z;
            if (above && c.complete) floor |= c.z;
            if (above && (closest < 0 || count(c.groups) < count(cache_[closest].groups))) closest = static_cast<long>(k);
        }
        // Both monotone directions: the winning region of an unrealizable U >= s is a floor
        // of W(s) (W(U) <= W(s)). QuickXplain's checks after an unrealizable U are subsets
        // of U, so one completion of U floors all of them; the early exit left only an
        // upper bound, so run U's fixpoint on from it (nu Z from U's last Z iterate). Only
        // for a U with the same system goals as s: then completing U costs about what
        // solving s does (a goal-free safety check is cheap, and completing a U with goals
        // for it would cost more than it saves).
        if (complete_for_floors && closest >= 0 && !cache_[closest].complete && same_goals(s, cache_[closest].groups)) {
            complete(static_cast<size_t>(closest));
            floor |= cache_[closest].z;
        }
        ++solved;
        if (z != bddtrue || floor != bddfalse) ++bounded;
        if (floor != bddfalse) ++floored;
        // The synthesizer's own fixpoint (gr1.cpp), on the sub-specification, with nu Z
        // started from `z` (>= W) and every mu Y from `floor` (<= W). The order was tuned
        // by the whole-spec verdict: no forced sifting per check.
        SolveOptions opts;
        opts.recycling = true;
        opts.sift_first_layer = false;
        FixpointBounds bounds;
        bounds.z_start = z;
        bounds.y_floor = floor;
        const Gr1Result r = solve_gr1(g_, guarantees(s), opts, bounds);
        cpre += r.cpre_calls;
        cache_.push_back(Check{s, r.realizable, r.complete, r.winning});
        if (g_verbose)
            std::fprintf(stderr, "[explain] %.2f s cpu: {%s}: %s (%s, %d Z iterations, %ld cpre, bounds z %d y %d nodes)\n",
                         cpu_seconds(), show(s).c_str(), r.realizable ? "realizable" : "unrealizable",
                         r.complete ? "complete" : "stopped early", r.outer_iterations, r.cpre_calls,
                         bdd_nodecount(z), bdd_nodecount(floor));
        return cache_.back();
    }

    /// Runs the unrealizable check `k`, stopped early, on to its fixpoint: nu Z from its last Z
    /// iterate (>= W), every mu Y from the winning regions of its completed supersets (<= W).
    void complete(size_t k) {
        const Set u = cache_[k].groups;
        FixpointBounds bounds;
        bounds.z_start = cache_[k].z;
        for (const Check& c : cache_)
            if (c.complete && c.groups != u && subset(u, c.groups)) bounds.y_floor |= c.z;
        SolveOptions opts;
        opts.recycling = true;
        opts.sift_first_layer = false;
        opts.early_exit = false;
        const Gr1Result r = solve_gr1(g_, guarantees(u), opts, bounds);
        if (r.realizable) throw std::runtime_error("a sub-specification decided unrealizable is realizable at its fixpoint (internal inconsistency)");
        cpre += r.cpre_calls;
        ++completed;
        cache_[k].complete = true;
        cache_[k].z = r.winning;
        if (g_verbose)
            std::fprintf(stderr, "[explain] %.2f s cpu: {%s}: completed for a floor (%d Z iterations, %ld cpre)\n",
                         cpu_seconds(), show(u).c_str(), r.outer_iterations, r.cpre_calls);
    }

    /// A verdict from a contained set; `z` must be an upper bound of W(s).
    const Check& remember(const Set& s, bool realizable, const bdd& z) {
        ++shortcuts;
        cache_.push_back(Check{s, realizable, false, z});
        return cache_.back();
    }
};

/// nu Z. /\_i mu Y. pre((J^e_i & Z') | Y') over the environment lines `env` (clustered
/// rho_e or a part of it) and goals `env_goals`, where
///   - `cooperative`: pre(T) = exists x'. rho_e & exists y'. T (some play of the whole game
///     meets every assumption; the system's moves are unconstrained);
///   - otherwise pre(T) = exists x'. rho_e & forall y'. (rho_s -> T) (the environment keeps
///     its assumptions against every answer of the system that keeps its safety guarantees).
/// In the cooperative case pre distributes over disjunction, so each mu Y is a backward
/// reachability from pre(J^e_i & Z') whose steps take the preimage of the last frontier only
/// (y' is projected out first: the preimage of a set of states is the environment's part
/// alone, exists x'. rho_e & exists y'. F'). Sifts at the Game's checkpoints.
bdd assumption_region(Game& g, const EnvClusters& env, const std::vector<bdd>& env_goals, bool cooperative) {
    auto pre = [&](const bdd& t) {
        bdd m = cooperative ? bdd_exist(t, g.cube_next_out) : bdd_appall(g.sys_trans, t, bddop_imp, g.cube_next_out);
        return env.exists(m);
    };
    bdd z = bddtrue;
    for (;;) {
        bdd z_next = z;
        const bdd z_primed = g.prime(z);
        for (const bdd& goal : env_goals) {
            const bdd goal_z = goal & z_primed;
            bdd y = bddfalse;
            if (cooperative) {
                bdd frontier = pre(goal_z) & z;
                while (frontier != bddfalse) {
                    g.checkpoint();
                    y |= frontier;
                    frontier = pre(g.prime(frontier)) & z & !y;
                }
            } else {
                for (;;) {
                    g.checkpoint();
                    bdd y_next = (pre(goal_z | g.prime(y)) & z) | y;
                    if (y_next == y) break;
                    y = y_next;
                }
            }
            z_next &= y;
        }
        if (z_next == z) return z;
        z = z_next;
    }
}

/// Vacuity oracle over assumption groups: does some play satisfy the assumptions in `s`
/// (plus the ungrouped ENV lines), whatever the system does?
struct Vacuity {
    Game& g;
    const std::vector<std::vector<bdd>>* lines;  ///< the line BDDs (for proper subsets only)
    const Grouping& gr;
    long checks = 0;

    /// With every assumption in force: the Game's own theta_e, rho_e (clustered) and J^e.
    bool satisfiable_all() {
        ++checks;
        if (g.env_init == bddfalse) return false;
        return (g.env_init & assumption_region(g, g.env_clusters_of(), g.env_goals, true)) != bddfalse;
    }

    bool satisfiable(const Set& s) {
        ++checks;
        const std::vector<std::vector<bdd>>& l = *lines;
        bdd init = bddtrue;
        std::vector<bdd> trans, goals;
        for (size_t k = 0; k < l[ENV_INIT].size(); ++k)
            if (gr.of[ENV_INIT][k] < 0 || s[gr.of[ENV_INIT][k]]) init &= l[ENV_INIT][k];
        for (size_t k = 0; k < l[ENV_TRANS].size(); ++k)
            if (gr.of[ENV_TRANS][k] < 0 || s[gr.of[ENV_TRANS][k]]) trans.push_back(l[ENV_TRANS][k]);
        for (size_t k = 0; k < l[ENV_LIVENESS].size(); ++k)
            if (gr.of[ENV_LIVENESS][k] < 0 || s[gr.of[ENV_LIVENESS][k]]) goals.push_back(l[ENV_LIVENESS][k]);
        if (goals.empty()) goals.push_back(bddtrue);
        if (init == bddfalse) return false;
        return (init & assumption_region(g, EnvClusters(trans, g.n_in), goals, true)) != bddfalse;
    }

    /// QuickXplain with "unsatisfiable" as the conflict.
    Set quickxplain(const Set& base, const std::vector<int>& c, bool delta_nonempty) {
        return quick_xplain(base, c, delta_nonempty, gr.n_groups,
                            [this](const Set& s) { return !satisfiable(s); });
    }
};

/// The BDD of every formula line of the sections `wanted` (out[section][line]; the other
/// sections stay empty), translating only the pool nodes those lines reach. The core search
/// needs the guarantee lines only: the 2,048 ENV_TRANS lines of the two-obstacle spec, alive
/// as single BDDs, would be carried by every garbage collection and sifting of every check.
std::vector<std::vector<bdd>> translate_sections(const Spec& s, const std::vector<int>& wanted) {
    std::vector<char> reach(s.nodes.size(), 0);
    for (int sec : wanted)
        for (int r : s.formulas[sec]) reach[r] = 1;
    for (size_t k = s.nodes.size(); k-- > 0;) {  // children precede parents
        if (!reach[k]) continue;
        const FormulaNode& n = s.nodes[k];
        if (n.op == FormulaNode::NOT || n.op == FormulaNode::AND || n.op == FormulaNode::OR || n.op == FormulaNode::XOR)
            reach[n.a] = 1;
        if (n.op == FormulaNode::AND || n.op == FormulaNode::OR || n.op == FormulaNode::XOR) reach[n.b] = 1;
    }
    const std::vector<bdd> node = translate_nodes(s, s.nodes.size(), &reach);
    std::vector<std::vector<bdd>> out(NUM_FORMULA_SECTIONS);
    for (int sec : wanted)
        for (int r : s.formulas[sec]) out[sec].push_back(node[r]);
    return out;
}

std::string bits_text(const std::vector<bool>& v) {
    std::string s;
    for (bool b : v) s += b ? '1' : '0';
    return s;
}

/// A play in which the system, keeping SYS_INIT and SYS_TRANS, forces a violation of the
/// assumptions: the co-Buchi fixpoint
///   F = mu Z. \/_i nu Y. cpre((!J^e_i | Z') & Y'),  cpre(T) = forall x'. rho_e -> exists y'. rho_s & T
/// (the complement of the environment's region of assumption_region), played from the
/// smallest initial state in F: the environment takes its smallest legal next input, the
/// system drops a Z layer when it can and otherwise stays in Y_{l,i} avoiding J^e_i; the
/// play ends when the environment has no legal move or a (state, i) repeats. Writes
/// `play: BITS` lines and `play_end: deadlock` or `play_end: cycle K goal I`.
void forcing_play(Game& g, std::ostream& out) {
    const size_t ni = g.env_goals.size();
    std::vector<bdd> zs{bddfalse};
    std::vector<std::vector<bdd>> ys;
    for (;;) {
        const bdd zp = g.prime(zs.back());
        bdd z_next = zs.back();
        std::vector<bdd> layer(ni);
        for (size_t i = 0; i < ni; ++i) {
            const bdd leave = (!g.env_goals[i]) | zp;
            bdd y = bddtrue;
            for (;;) {
                bdd y_next = g.forall_env(bdd_appex(g.sys_trans, leave & g.prime(y), bddop_and, g.cube_next_out)) & y;
                if (y_next == y) break;
                y = y_next;
            }
            layer[i] = y;
            z_next |= y;
        }
        if (z_next == zs.back()) break;
        ys.push_back(layer);
        zs.push_back(z_next);
    }
    const int n = g.spec.num_bits();
    std::vector<int> cur, nin, nout;
    for (int b = 0; b < n; ++b) cur.push_back(cur_var(b));
    for (int b = 0; b < g.n_in; ++b) nin.push_back(next_var(b));
    for (int b = g.n_in; b < n; ++b) nout.push_back(next_var(b));
    const bdd start = g.env_init & g.sys_init & zs.back();
    if (start == bddfalse) {
        out << "play_end: none\n";
        return;
    }
    std::vector<bool> state = smallest_assignment(start, cur);
    std::map<std::pair<std::vector<bool>, size_t>, size_t> seen;
    size_t layer = 0, goal = 0;
    bool have_goal = false;
    const size_t max_steps = 400;
    for (size_t step = 0;; ++step) {
        const bdd here = cube_of(cur, state);
        size_t l = 1;
        while (l < zs.size() && (here & zs[l]) == bddfalse) ++l;
        if (l == zs.size()) throw std::runtime_error("the forcing play left the forcing region (internal inconsistency)");
        if (!have_goal || l - 1 != layer) {
            layer = l - 1;
            goal = 0;
            while (goal < ni && (here & ys[layer][goal]) == bddfalse) ++goal;
            have_goal = true;
        }
        auto key = std::make_pair(state, goal);
        if (seen.count(key)) {
            out << "play_end: cycle " << seen[key] << " goal " << goal << "\n";
            return;
        }
        seen[key] = step;
        out << "play: " << bits_text(state) << "\n";
        if (step >= max_steps) {
            out << "play_end: truncated\n";
            return;
        }
        const bdd inputs = g.env_trans_at(here);  // `here` is a full state cube: the cofactor
        if (inputs == bddfalse) {
            out << "play_end: deadlock\n";
            return;
        }
        const std::vector<bool> xin = smallest_assignment(inputs, nin);
        const bdd moves = bdd_exist(g.sys_trans & here & cube_of(nin, xin), g.cube_cur);
        bdd drop = moves & g.prime(zs[layer]);
        if (drop == bddfalse) drop = moves & bdd_exist((!g.env_goals[goal]) & here, g.cube_cur) & g.prime(ys[layer][goal]);
        if (drop == bddfalse) throw std::runtime_error("the forcing strategy has no move (internal inconsistency)");
        const std::vector<bool> yout = smallest_assignment(drop, nout);
        for (int b = 0; b < g.n_in; ++b) state[b] = xin[b];
        for (int b = g.n_in; b < n; ++b) state[b] = yout[b - g.n_in];
    }
}

int run(const std::string& groups_path, const std::string& input, bool checks_only, bool baseline_core,
        const std::string& guess_text) {
    const double t0 = cpu_seconds();
    Spec spec = read_slugsin(input);
    BddOptions bopts;
    bopts.verbose = false;
    Game game(spec, bopts);
    if (g_verbose) std::fprintf(stderr, "[explain] %.2f s cpu: game built\n", cpu_seconds());
    // The BDD of each formula line, built only when a sub-specification needs it (after the
    // verdict): alive during the verdict they would slow every sifting and skew the order.
    // The core search needs the guarantee lines, the vacuity core the assumption lines.
    std::vector<std::vector<bdd>> lines;
    auto need_lines = [&](bool assumptions) {
        lines = translate_sections(spec, assumptions ? std::vector<int>{ENV_INIT, ENV_TRANS, ENV_LIVENESS}
                                                     : std::vector<int>{SYS_INIT, SYS_TRANS, SYS_LIVENESS});
        if (g_verbose) std::fprintf(stderr, "[explain] %.2f s cpu: %d nodes with the lines\n", cpu_seconds(), bdd_getnodenum());
    };
    // Without a GROUPS file every formula line is a group of its own, numbered in section order.
    Grouping groups;
    if (!groups_path.empty()) {
        groups = read_groups(groups_path, spec);
    } else {
        groups.of.resize(NUM_FORMULA_SECTIONS);
        for (int sec = 0; sec < NUM_FORMULA_SECTIONS; ++sec)
            for (size_t k = 0; k < spec.formulas[sec].size(); ++k) {
                groups.of[sec].push_back(groups.n_groups++);
                groups.assumption.push_back(sec == ENV_INIT || sec == ENV_TRANS || sec == ENV_LIVENESS);
            }
    }
    std::vector<int> guarantees, assumptions;
    for (int k = 0; k < groups.n_groups; ++k) (groups.assumption[k] ? assumptions : guarantees).push_back(k);
    // Groups that name no line (possible in a hand-written file) are neither: skip them.
    auto used = [&](int k) {
        for (int sec = 0; sec < NUM_FORMULA_SECTIONS; ++sec)
            for (int v : groups.of[sec])
                if (v == k) return true;
        return false;
    };
    std::vector<int> gs, as;
    for (int k : guarantees)
        if (used(k)) gs.push_back(k);
    for (int k : assumptions)
        if (used(k)) as.push_back(k);

    CoreSearch search(game, lines, groups);
    Set all(groups.n_groups, false), none(groups.n_groups, false);
    for (int k : gs) all[k] = true;
    // --coreGuess G,G,...: guarantee groups (precondition checked: each one is a group
    // of the search with a line).
    Set guess(groups.n_groups, false);
    bool guessed = false;
    if (!guess_text.empty()) {
        std::stringstream gs_text(guess_text);
        std::string item;
        while (std::getline(gs_text, item, ',')) {
            char* end = nullptr;
            const long grp = std::strtol(item.c_str(), &end, 10);
            if (item.empty() || *end != '\0' || grp < 0 || grp >= groups.n_groups || !all[grp])
                throw SpecError("slugs: error: --coreGuess: '" + item + "' is not a guarantee group of this spec");
            guess[grp] = true;
            guessed = true;
        }
    }
    const double t_setup = cpu_seconds();
    bool unrealizable = false;
    int failed_goal = -1;  // the system goal whose mu Y failed the initial condition in the verdict
    if (!checks_only) {
        // The whole spec is the Game itself: decide it with the synthesizer's own fixpoint
        // (gr1.cpp) and seed the cache with its Z.
        SolveOptions sopts;
        sopts.recycling = true;
        const Gr1Result whole = solve_gr1(game, sopts);
        search.seed(all, whole.realizable, whole.complete, whole.winning);
        unrealizable = !whole.realizable;
        failed_goal = whole.failed_goal;
        std::printf("verdict: %s\n", unrealizable ? "unrealizable" : "realizable");
    }
    std::fflush(stdout);  // the caller may start the counterstrategy while the core search runs
    const double t_verdict = cpu_seconds();
    if (unrealizable) {
        need_lines(false);
        // QuickXplain keeps the first half of its candidates in force while it searches the
        // second, so the front of the list is what it tries first, and the checks of the
        // first candidates alone come first. Order: the groups without a system goal (their
        // sets are safety games, cheap to decide), then the group of the goal whose mu Y
        // failed the initial condition in the verdict (the goal the conflict surely needs),
        // then the other goals. Any order gives a minimal core; when the minimal core is
        // unique, this one.
        std::vector<int> order;
        auto has_line = [&](int grp, int sec, int only) {
            for (size_t k = 0; k < groups.of[sec].size(); ++k)
                if (groups.of[sec][k] == grp && (only < 0 || static_cast<int>(k) == only)) return true;
            return false;
        };
        if (baseline_core) {
            order = gs;
        } else {
            for (int k : gs)
                if (!has_line(k, SYS_LIVENESS, -1)) order.push_back(k);
            for (int k : gs)
                if (failed_goal >= 0 && has_line(k, SYS_LIVENESS, failed_goal)) order.push_back(k);
            for (int k : gs)
                if (has_line(k, SYS_LIVENESS, -1) && !(failed_goal >= 0 && has_line(k, SYS_LIVENESS, failed_goal)))
                    order.push_back(k);
        }
        // Groups with the same lines (as BDDs: the same SYS_INIT and SYS_TRANS conjunctions
        // and the same goals, in order) are interchangeable in every check: a set with one
        // of them has the operator of the set with the other. So only the first of each kind
        // (in `order`) is a candidate; a minimal core without the others is a minimal core
        // of the whole, and every core naming the first has the others as alternatives
        // (`same_lines: FIRST OTHER ...`). Off with --baselineCore.
        std::vector<int> same_as(groups.n_groups, -1);
        if (!baseline_core) {
            struct Lines {
                bdd init = bddtrue, trans = bddtrue;
                std::vector<bdd> goals;
                bool operator==(const Lines& o) const { return init == o.init && trans == o.trans && goals == o.goals; }
            };
            auto lines_of = [&](int grp) {
                Lines l;
                for (size_t k = 0; k < groups.of[SYS_INIT].size(); ++k)
                    if (groups.of[SYS_INIT][k] == grp) l.init &= lines[SYS_INIT][k];
                for (size_t k = 0; k < groups.of[SYS_TRANS].size(); ++k)
                    if (groups.of[SYS_TRANS][k] == grp) l.trans &= lines[SYS_TRANS][k];
                for (size_t k = 0; k < groups.of[SYS_LIVENESS].size(); ++k)
                    if (groups.of[SYS_LIVENESS][k] == grp) l.goals.push_back(lines[SYS_LIVENESS][k]);
                return l;
            };
            std::vector<int> kept;
            std::vector<Lines> kept_lines;
            for (int k : order) {
                Lines l = lines_of(k);
                size_t j = 0;
                while (j < kept.size() && !(kept_lines[j] == l)) ++j;
                if (j < kept.size()) {
                    same_as[k] = kept[j];
                    if (guess[k]) guess[k] = false, guess[kept[j]] = true;
                } else {
                    kept.push_back(k);
                    kept_lines.push_back(l);
                }
            }
            order = kept;
            for (int k : kept) {
                std::string others;
                for (int o = 0; o < groups.n_groups; ++o)
                    if (same_as[o] == k) others += " " + std::to_string(o);
                if (!others.empty()) std::printf("same_lines: %d%s\n", k, others.c_str());
            }
        }
        search.complete_for_floors = !baseline_core;
        std::string outcome;
        Set core = search.unrealizable(none) ? none
                   : guessed                 ? search.from_guess(guess, order, outcome)
                                             : search.quickxplain(none, order, false);
        std::printf("core: %s\n", show(core).c_str());
        if (!outcome.empty()) std::printf("core_guess: %s\n", outcome.c_str());
        std::printf("stats: %ld checks solved (%ld from known bounds), %ld by contained sets, %ld completed for floors "
                    "(%ld solved from a floor), %ld cpre, %.2f s cpu\n",
                    search.solved, search.bounded, search.shortcuts, search.completed, search.floored, search.cpre,
                    cpu_seconds() - t0);
        std::printf("timing: setup %.3f verdict %.3f core %.3f\n", t_setup - t0, t_verdict - t_setup,
                    cpu_seconds() - t_verdict);
        std::fflush(stdout);
        return 0;
    }
    // Realizable: vacuity, then well-separation (with the play that shows a violation).
    const double t_vac = cpu_seconds();
    Vacuity vac{game, &lines, groups};
    const bool vacuous = !vac.satisfiable_all();  // every assumption line is in force
    std::printf("vacuous: %d\n", vacuous ? 1 : 0);
    if (vacuous) {
        need_lines(true);
        Set core = !vac.satisfiable(none) ? none : vac.quickxplain(none, as, false);
        std::printf("vacuity_core: %s\n", show(core).c_str());
    }
    const double t1 = cpu_seconds();
    const bdd keeps = assumption_region(game, game.env_clusters_of(), game.env_goals, false);
    const bool separated = (game.env_init & game.sys_init & !keeps) == bddfalse;
    std::printf("well_separated: %d\n", separated ? 1 : 0);
    std::ostringstream play;
    if (!separated) {
        game.freeze_order();
        forcing_play(game, play);
    }
    std::fputs(play.str().c_str(), stdout);
    std::printf("stats: vacuity %ld checks, well-separation %.2f s cpu, %.2f s cpu in all\n", vac.checks,
                cpu_seconds() - t1, cpu_seconds() - t0);
    std::printf("timing: setup %.3f verdict %.3f vacuity %.3f separation %.3f\n", t_setup - t0,
                t_verdict - t_setup, t1 - t_vac, cpu_seconds() - t1);
    std::fflush(stdout);
    return 0;
}

}  // namespace

int explain_main(int argc, char** argv) {
    std::string groups, input;
    std::string guess;
    bool checks_only = false, baseline_core = false;
    for (int k = 2; k < argc; ++k) {
        if (!std::strcmp(argv[k], "--verbose")) g_verbose = true;
        else if (!std::strcmp(argv[k], "--baselineCore")) baseline_core = true;
        else if (!std::strcmp(argv[k], "--groups") && k + 1 < argc) groups = argv[++k];
        else if (!std::strcmp(argv[k], "--checksOnly")) checks_only = true;
        else if (!std::strcmp(argv[k], "--coreGuess") && k + 1 < argc) guess = argv[++k];
        else if (argv[k][0] == '-' && argv[k][1] != '\0') {
            std::fprintf(stderr, "slugs: error: unknown option '%s' for --explain\n", argv[k]);
            return 1;
        } else if (input.empty()) input = argv[k];
        else {
            std::fprintf(stderr, "slugs: error: unexpected argument '%s'\n", argv[k]);
            return 1;
        }
    }
    if (input.empty()) {
        std::fprintf(stderr, "usage: slugs --explain [--groups GROUPS] [--checksOnly] [--baselineCore] [--coreGuess G,G,...] [--verbose] INPUT.slugsin\n");
        return 1;
    }
    try {
        return run(groups, input, checks_only, baseline_core, guess);
    } catch (const SpecError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "slugs: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "slugs: internal error: %s\n", e.what());
        return 1;
    }
}

}  // namespace gk
