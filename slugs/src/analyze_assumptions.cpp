// --analyzeAssumptions (see analyze_assumptions.hpp).
#include "analyze_assumptions.hpp"

#include <algorithm>

#include "plain_game.hpp"

namespace gk {
namespace {

std::vector<std::string> names_of(const Spec& spec, Section s, const char* kind) {
    std::vector<std::string> out;
    for (size_t k = 0; k < spec.formulas[s].size(); ++k) {
        const std::string& named = spec.property_names[s][k];
        out.push_back(named.empty() ? std::string(kind) + " " + std::to_string(k + 1) : named);
    }
    return out;
}

/// Strict inclusion of sets, a < b.
bool strictly_within(const bdd& a, const bdd& b) { return a != b && bdd_imp(a, b) == bddtrue; }

/// The positions reachable from theta_e & theta_s in the most general strategy of `d`.
bdd most_general_reachable(const PlainGame& p, const ReactiveDistances& d) {
    std::vector<bdd> strategy;
    for (const std::vector<bdd>& rounds : d.paths) {
        bdd covered = bddfalse, s = bddfalse;
        for (const bdd& paths : rounds) {
            const bdd fresh = bdd_exist(paths, p.cube_next_out) & !covered;
            s |= fresh & paths;
            covered |= fresh;
        }
        strategy.push_back(s);
    }
    bdd switch_points = p.env_init & p.sys_init;
    bdd reached = switch_points;
    for (;;) {
        bdd all = reached;
        for (size_t j = 0; j < strategy.size(); ++j) {
            bdd inner = switch_points;
            for (;;) {
                const bdd steps = inner & strategy[j];
                switch_points |= p.unprime(bdd_exist(steps & p.sys_goals[j], p.cube_cur));
                const bdd wider = inner | p.unprime(bdd_exist(steps, p.cube_cur));
                if (wider == inner) break;
                inner = wider;
            }
            all |= inner;
        }
        if (all == reached) return reached;
        reached = all;
    }
}

/// The verdict on one dropped assumption (its name is already written).
/// Each judged game is harder than the reference (rho_e weaker, or TRUE with an environment
/// goal fewer), so it starts from the reference's limits (`start`, plain_game.cpp) and stops
/// as soon as it is lost.
void judge(const PlainGame& p, const ReactiveDistances& ref, const WarmStart& start, const bdd& reachable,
           bool redundant, std::ostream& out) {
    const ReactiveDistances now = reactive_distances(p, start, false, true);
    if (!now.complete || !p.standard_initial(now.winning)) {
        out << "is crucially needed.\n";
        return;
    }
    if (strictly_within(now.winning, ref.winning)) {
        out << (strictly_within(now.winning & p.env_init, ref.winning & p.env_init)
                    ? "makes more positions winning, which helps for satisfying the GR(1) robotics semantics.\n"
                    : "makes more positions winning, but without any effect of the GR(1) robotics semantics.\n");
        return;
    }
    if (redundant) {
        out << "is redundant and implied by the other safety assumptions.\n";
        return;
    }
    bool any = false;
    for (size_t j = 0; j < now.distance.size(); ++j) {
        bool needed = false, in_general = false;
        const std::vector<bdd>& r = ref.distance[j];
        for (size_t k = 0; k < now.distance[j].size(); ++k) {
            const bdd& before = r[std::min(r.size() - 1, k)];
            if (before == now.distance[j][k]) continue;
            needed = true;
            if ((before & !now.distance[j][k] & reachable) != bddfalse) in_general = true;
        }
        if (!needed) continue;
        out << (any ? ", " : "makes reaching the system goals ") << j;
        if (!in_general) out << " (but not in most general stategy)";
        any = true;
    }
    out << (any ? " easier for the system.\n" : "is superfluous.\n");
}

}  // namespace

std::vector<std::string> safety_assumption_names(const Spec& spec) {
    return names_of(spec, ENV_TRANS, "Safety Assumption");
}

std::vector<std::string> liveness_assumption_names(const Spec& spec) {
    std::vector<std::string> out = names_of(spec, ENV_LIVENESS, "Liveness Assumption");
    if (out.empty()) out.push_back("Automatically added TRUE liveness assumption");
    return out;
}

void analyze_assumptions(Game& g, std::ostream& out) {
    PlainGame p(g);
    const ReactiveDistances ref = reactive_distances(p);
    if (!p.standard_initial(ref.winning)) {
        out << "Starting with an unrealizable specification --> Analyzing the assumptions does not make sense.\n";
        return;
    }
    out << "Starting with a realizable specification (in the standard GR(1) semantics).\n\n";
    const bdd reachable = most_general_reachable(p, ref);

    const std::vector<bdd> parts = translate_lines(g.spec)[ENV_TRANS];
    const bdd env_trans = p.env_trans;
    WarmStart from_ref;
    from_ref.z = ref.winning;
    from_ref.x = &ref.x;
    const std::vector<std::string> safety_names = safety_assumption_names(g.spec);
    for (size_t i = 0; i < parts.size(); ++i) {
        bdd rest = bddtrue;
        for (size_t k = 0; k < parts.size(); ++k)
            if (k != i) rest &= parts[k];
        p.env_trans = rest;
        out << "\"" << safety_names[i] << "\" ";
        judge(p, ref, from_ref, reachable, rest == env_trans, out);
    }

    // SLUGS a188d83 drops rho_e altogether while it judges the liveness assumptions.
    const std::vector<bdd> goals = p.env_goals;
    const std::vector<std::string> liveness_names = liveness_assumption_names(g.spec);
    p.env_trans = bddtrue;
    for (size_t i = 0; i < goals.size(); ++i) {
        p.env_goals.clear();
        WarmStart fewer_goals = from_ref;
        for (size_t k = 0; k < goals.size(); ++k)
            if (k != i) p.env_goals.push_back(goals[k]), fewer_goals.env_goal.push_back(static_cast<int>(k));
        out << "\"" << liveness_names[i] << "\" ";
        judge(p, ref, fewer_goals, reachable, false, out);
    }
}

}  // namespace gk
