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
#include <cstring>
#include <ctime>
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

namespace gk {
namespace {

const char* const kSectionNames[NUM_FORMULA_SECTIONS] = {"ENV_INIT", "SYS_INIT", "ENV_TRANS",
                                                         "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS"};

bool g_verbose = false;

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// The BDD of every formula line, section by section (the node pool translated once more;
/// Game keeps only the conjunctions).
std::vector<std::vector<bdd>> line_bdds(const Spec& s) {
    std::vector<bdd> node(s.nodes.size());
    for (size_t k = 0; k < s.nodes.size(); ++k) {
        const FormulaNode& n = s.nodes[k];
        switch (n.op) {
            case FormulaNode::FALSE_: node[k] = bddfalse; break;
            case FormulaNode::TRUE_: node[k] = bddtrue; break;
            case FormulaNode::VAR: node[k] = bdd_ithvar(n.primed ? next_var(n.a) : cur_var(n.a)); break;
            case FormulaNode::NOT: node[k] = !node[n.a]; break;
            case FormulaNode::AND: node[k] = node[n.a] & node[n.b]; break;
            case FormulaNode::OR: node[k] = node[n.a] | node[n.b]; break;
            case FormulaNode::XOR: node[k] = node[n.a] ^ node[n.b]; break;
        }
    }
    std::vector<std::vector<bdd>> out(NUM_FORMULA_SECTIONS);
    for (int sec = 0; sec < NUM_FORMULA_SECTIONS; ++sec)
        for (int r : s.formulas[sec]) out[sec].push_back(node[r]);
    return out;
}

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

/// The system's side of a sub-specification: the guarantees of a set of groups plus the
/// ungrouped lines; the assumptions are the Game's (all of them).
struct SysPart {
    bdd init = bddtrue, trans = bddtrue;
    std::vector<bdd> goals;  ///< never empty (TRUE when no goal is in force)
};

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
        : g_(g), lines_(lines), gr_(gr) {}

    /// Records a verdict computed elsewhere (the whole spec, by solve_gr1).
    void seed(const Set& s, bool realizable, bool complete, const bdd& z) {
        cache_.push_back(Check{s, realizable, complete, z});
    }

    /// Is the spec with the guarantee groups `s` (and every assumption) unrealizable?
    bool unrealizable(const Set& s) { return !check(s).realizable; }

    long solved = 0, shortcuts = 0, cpre = 0;

    /// QuickXplain: a minimal set of the guarantee groups `c` that is unrealizable together
    /// with `base` (which must be realizable on its own, and `base + c` unrealizable).
    Set quickxplain(const Set& base, const std::vector<int>& c, bool delta_nonempty) {
        if (delta_nonempty && unrealizable(base)) return Set(gr_.n_groups, false);
        if (c.size() == 1) {
            Set one(gr_.n_groups, false);
            one[c[0]] = true;
            return one;
        }
        std::vector<int> c1(c.begin(), c.begin() + c.size() / 2), c2(c.begin() + c.size() / 2, c.end());
        Set b1 = base;
        for (int k : c1) b1[k] = true;
        Set d2 = quickxplain(b1, c2, !c1.empty());
        Set b2 = base;
        bool d2_nonempty = false;
        for (size_t k = 0; k < d2.size(); ++k)
            if (d2[k]) b2[k] = true, d2_nonempty = true;
        Set d1 = quickxplain(b2, c1, d2_nonempty);
        for (size_t k = 0; k < d1.size(); ++k) d1[k] = d1[k] || d2[k];
        return d1;
    }

private:
    Game& g_;
    const std::vector<std::vector<bdd>>& lines_;
    const Grouping& gr_;
    std::vector<Check> cache_;

    SysPart sys_part(const Set& s) const {
        SysPart p;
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

    bool init_ok(const bdd& sys_init, const bdd& w) const {
        bdd some_output = bdd_appex(sys_init, w, bddop_and, g_.cube_cur_out);
        return bdd_appall(g_.env_init, some_output, bddop_imp, g_.cube_cur_in) == bddtrue;
    }

    const Check& check(const Set& s) {
        bdd z = bddtrue, floor = bddfalse;
        for (const Check& c : cache_) {
            if (c.groups == s) return c;
            const bool below = subset(c.groups, s), above = subset(s, c.groups);
            if (below && !c.realizable) return remember(s, false, c.z);  // W(s) <= W(c) <= c.z
            if (above && c.realizable) return remember(s, true, bddtrue);
            if (below) z &= c.z;
            if (above && c.complete) floor |= c.z;
        }
        const SysPart p = sys_part(s);
        ++solved;
        return solve(s, p, z, floor);
    }

    /// A verdict from a contained set; `z` must be an upper bound of W(s).
    const Check& remember(const Set& s, bool realizable, const bdd& z) {
        ++shortcuts;
        cache_.push_back(Check{s, realizable, false, z});
        return cache_.back();
    }

    /// The realizability fixpoint of docs/slugs.md ("Algorithm") for the sub-spec `p`, with
    /// nu Z started from `z` (>= W) and every mu Y from `floor` (<= W); stops early when the
    /// initial condition fails (Z only shrinks).
    const Check& solve(const Set& s, const SysPart& p, bdd z, const bdd& floor) {
        const size_t ni = g_.env_goals.size();
        std::vector<bdd> stay_trans(ni);
        for (size_t i = 0; i < ni; ++i) stay_trans[i] = p.trans & !g_.env_goals[i];
        auto done = [&](bool realizable, bool complete, const bdd& zz) -> const Check& {
            cache_.push_back(Check{s, realizable, complete, zz});
            if (g_verbose)
                std::fprintf(stderr, "[explain] %.2f s cpu: {%s}: %s\n", cpu_seconds(), show(s).c_str(),
                             realizable ? "realizable" : "unrealizable");
            return cache_.back();
        };
        if (!init_ok(p.init, z)) return done(false, false, z);
        // Recycling: nu X at (goal j, layer k, i) starts from its value in the previous Z
        // iteration, an upper bound because Z and (by induction) every Y layer only shrink;
        // `final_[j]` says whether that iteration's last layer was the Y fixpoint (then its
        // values bound every later layer too).
        std::vector<std::vector<std::vector<bdd>>> recycled(p.goals.size());
        std::vector<bool> final_(p.goals.size(), false);
        for (;;) {
            bdd z_next = z;
            const bdd z_primed = g_.prime(z);
            for (size_t j = 0; j < p.goals.size(); ++j) {
                const bdd goal_and_z = p.goals[j] & z_primed;
                std::vector<std::vector<bdd>> this_rec;
                bool this_final = false;
                bdd y = floor & z;
                for (size_t k = 0;; ++k) {
                    g_.checkpoint();
                    const bdd reach_moves = bdd_appex(p.trans, goal_and_z | g_.prime(y), bddop_and, g_.cube_next_out);
                    bdd y_next = y;
                    std::vector<bdd> xs(ni);
                    for (size_t i = 0; i < ni; ++i) {
                        bdd x = z;
                        if (k < recycled[j].size()) x &= recycled[j][k][i];
                        else if (final_[j] && !recycled[j].empty()) x &= recycled[j].back()[i];
                        for (;;) {
                            ++cpre;
                            bdd stay = stay_trans[i] == bddfalse
                                           ? bddfalse
                                           : bdd_appex(stay_trans[i], g_.prime(x), bddop_and, g_.cube_next_out);
                            bdd x_new = g_.forall_env(reach_moves | stay) & x;
                            if (x_new == x) break;
                            x = x_new;
                            g_.checkpoint();
                        }
                        xs[i] = x;
                        y_next |= x;
                    }
                    this_rec.push_back(xs);
                    if (y_next == y) {
                        this_final = true;
                        break;
                    }
                    y = y_next;
                    if (y == z) break;
                }
                recycled[j].swap(this_rec);
                final_[j] = this_final;
                z_next &= y;
                if (!init_ok(p.init, z_next)) return done(false, false, z_next);
            }
            if (z_next == z) break;
            z = z_next;
        }
        return done(init_ok(p.init, z), true, z);
    }
};

/// nu Z. /\_i mu Y. pre((J^e_i & Z') | Y') where pre(T) = exists x'. rho_e & exists y'. T
/// when `cooperative` (some play of the whole game meets every assumption), and
/// pre(T) = exists x'. rho_e & forall y'. (rho_s -> T) otherwise (the environment keeps its
/// assumptions against every answer of the system that keeps its safety guarantees).
/// The environment lines in force are `env_trans` (nullptr: the Game's own rho_e, whose
/// clusters quantify early; rho_e is never built as one BDD) and `env_goals`.
bdd assumption_region(const Game& g, const bdd* env_trans, const std::vector<bdd>& env_goals, bool cooperative) {
    const bool whole = env_trans == nullptr;
    auto pre = [&](const bdd& t) {
        bdd m = cooperative ? bdd_exist(t, g.cube_next_out) : bdd_appall(g.sys_trans, t, bddop_imp, g.cube_next_out);
        return whole ? g.exists_env(m) : bdd_appex(*env_trans, m, bddop_and, g.cube_next_in);
    };
    bdd z = bddtrue;
    for (;;) {
        bdd z_next = z;
        const bdd z_primed = g.prime(z);
        for (const bdd& goal : env_goals) {
            const bdd goal_z = goal & z_primed;
            bdd y = bddfalse;
            for (;;) {
                bdd y_next = (pre(goal_z | g.prime(y)) & z) | y;
                if (y_next == y) break;
                y = y_next;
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
    const Game& g;
    const std::vector<std::vector<bdd>>& lines;
    const Grouping& gr;
    long checks = 0;

    bool satisfiable(const Set& s) {
        ++checks;
        bdd init = bddtrue, trans = bddtrue;
        std::vector<bdd> goals;
        for (size_t k = 0; k < lines[ENV_INIT].size(); ++k)
            if (gr.of[ENV_INIT][k] < 0 || s[gr.of[ENV_INIT][k]]) init &= lines[ENV_INIT][k];
        for (size_t k = 0; k < lines[ENV_TRANS].size(); ++k)
            if (gr.of[ENV_TRANS][k] < 0 || s[gr.of[ENV_TRANS][k]]) trans &= lines[ENV_TRANS][k];
        for (size_t k = 0; k < lines[ENV_LIVENESS].size(); ++k)
            if (gr.of[ENV_LIVENESS][k] < 0 || s[gr.of[ENV_LIVENESS][k]]) goals.push_back(lines[ENV_LIVENESS][k]);
        if (goals.empty()) goals.push_back(bddtrue);
        if (init == bddfalse) return false;
        return (init & assumption_region(g, &trans, goals, true)) != bddfalse;
    }

    /// QuickXplain with "unsatisfiable" as the conflict.
    Set quickxplain(const Set& base, const std::vector<int>& c, bool delta_nonempty) {
        if (delta_nonempty && !satisfiable(base)) return Set(gr.n_groups, false);
        if (c.size() == 1) {
            Set one(gr.n_groups, false);
            one[c[0]] = true;
            return one;
        }
        std::vector<int> c1(c.begin(), c.begin() + c.size() / 2), c2(c.begin() + c.size() / 2, c.end());
        Set b1 = base;
        for (int k : c1) b1[k] = true;
        Set d2 = quickxplain(b1, c2, true);
        Set b2 = base;
        bool d2_nonempty = false;
        for (size_t k = 0; k < d2.size(); ++k)
            if (d2[k]) b2[k] = true, d2_nonempty = true;
        Set d1 = quickxplain(b2, c1, d2_nonempty);
        for (size_t k = 0; k < d1.size(); ++k) d1[k] = d1[k] || d2[k];
        return d1;
    }
};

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

int run(const std::string& groups_path, const std::string& input, bool checks_only) {
    const double t0 = cpu_seconds();
    Spec spec = read_slugsin(input);
    BddOptions bopts;
    bopts.verbose = false;
    Game game(spec, bopts);
    if (g_verbose) std::fprintf(stderr, "[explain] %.2f s cpu: game built\n", cpu_seconds());
    const std::vector<std::vector<bdd>> lines = line_bdds(spec);
    if (g_verbose) std::fprintf(stderr, "[explain] %.2f s cpu: %d nodes for the lines\n", cpu_seconds(), bdd_getnodenum());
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
    const double t_setup = cpu_seconds();
    bool unrealizable = false;
    if (!checks_only) {
        // The whole spec is the Game itself: decide it with the synthesizer's own fixpoint
        // (gr1.cpp) and seed the cache with its Z.
        SolveOptions sopts;
        sopts.recycling = true;
        const Gr1Result whole = solve_gr1(game, sopts);
        search.seed(all, whole.realizable, whole.complete, whole.winning);
        unrealizable = !whole.realizable;
        std::printf("verdict: %s\n", unrealizable ? "unrealizable" : "realizable");
    }
    std::fflush(stdout);  // the caller may start the counterstrategy while the core search runs
    const double t_verdict = cpu_seconds();
    if (unrealizable) {
        Set core = search.unrealizable(none) ? none : search.quickxplain(none, gs, false);
        std::printf("core: %s\n", show(core).c_str());
        std::printf("stats: %ld checks solved, %ld by contained sets, %ld cpre, %.2f s cpu\n", search.solved,
                    search.shortcuts, search.cpre, cpu_seconds() - t0);
        std::printf("timing: setup %.3f verdict %.3f core %.3f\n", t_setup - t0, t_verdict - t_setup,
                    cpu_seconds() - t_verdict);
        std::fflush(stdout);
        return 0;
    }
    // Realizable: vacuity, then well-separation (with the play that shows a violation).
    const double t_vac = cpu_seconds();
    Vacuity vac{game, lines, groups};
    Set all_a(groups.n_groups, false);
    for (int k : as) all_a[k] = true;
    const bool vacuous = !vac.satisfiable(all_a);
    std::printf("vacuous: %d\n", vacuous ? 1 : 0);
    if (vacuous) {
        Set core = !vac.satisfiable(none) ? none : vac.quickxplain(none, as, false);
        std::printf("vacuity_core: %s\n", show(core).c_str());
    }
    const double t1 = cpu_seconds();
    const bdd keeps = assumption_region(game, nullptr, game.env_goals, false);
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
    bool checks_only = false;
    for (int k = 2; k < argc; ++k) {
        if (!std::strcmp(argv[k], "--verbose")) g_verbose = true;
        else if (!std::strcmp(argv[k], "--groups") && k + 1 < argc) groups = argv[++k];
        else if (!std::strcmp(argv[k], "--checksOnly")) checks_only = true;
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
        std::fprintf(stderr, "usage: slugs --explain [--groups GROUPS] [--checksOnly] [--verbose] INPUT.slugsin\n");
        return 1;
    }
    try {
        return run(groups, input, checks_only);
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
