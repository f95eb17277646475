// --analyzeSafetyLivenessInteraction (see safety_liveness.hpp).
#include "safety_liveness.hpp"

#include "plain_game.hpp"

namespace gk {
namespace {

const char* const kRule = "+--------+----------+--------+----------++---------------------+--------------------+\n";

/// A cell of the matrix: `width` characters, the mark centred as SLUGS places it.
const char* cell(bool on, int kind) {
    switch (kind) {
        case 0: return on ? "   +   " : "   -   ";                        // safety columns
        case 1: return on ? "    +    " : "    -    ";                    // liveness columns
        case 2: return on ? "         yes        " : "         no         ";  // classical
        default: return on ? "        yes        " : "        no         ";  // robotics
    }
}

}  // namespace

void analyze_safety_liveness(Game& g, std::ostream& out) {
    PlainGame p(g);
    const bdd env_trans = p.env_trans, sys_trans = p.sys_trans;
    const std::vector<bdd> env_goals = p.env_goals, sys_goals = p.sys_goals;

    out << "Realizability matrix when activating/deactivating some specification parts:\n\n";
    out << "+-------------------+-------------------++------------------------------------------+\n";
    out << "| Assumptions       | Guarantees        || Results                                  |\n";
    out << "+--------+----------+--------+----------++---------------------+--------------------+\n";
    out << "| Safety | Liveness | Safety | Liveness || Classical semantics | Robotics semantics |\n";
    out << kRule;
    bool classical[16], robotics[16];
    for (int k = 0; k < 16; ++k) {
        const bool env_safety = k & 8, env_liveness = k & 4, sys_safety = k & 2, sys_liveness = k & 1;
        p.env_trans = env_safety ? env_trans : bddtrue;
        p.env_goals = env_liveness ? env_goals : std::vector<bdd>{bddtrue};
        p.sys_trans = sys_safety ? sys_trans : bddtrue;
        p.sys_goals = sys_liveness ? sys_goals : std::vector<bdd>{bddtrue};
        const bdd w = p.winning();
        classical[k] = p.standard_initial(w);
        robotics[k] = p.robotics_initial(w);
        out << "| " << cell(env_safety, 0) << "| " << cell(env_liveness, 1) << "| " << cell(sys_safety, 0) << "| "
            << cell(sys_liveness, 1) << "|| " << cell(classical[k], 2) << "| " << cell(robotics[k], 3) << "|\n";
    }
    out << kRule << "\n";

    if (!classical[15] || !robotics[15]) {
        // f = "safetyGuaranteesFailed", the one extra output: f' <-> (!rho_s | f), goal !f'.
        PlainGame q(g, 1);
        const int f = g.spec.num_bits();
        const bdd failed = bdd_ithvar(cur_var(f)), failed_next = bdd_ithvar(next_var(f));
        q.sys_trans = bdd_biimp(failed_next, (!sys_trans) | failed);
        q.sys_goals.push_back(!failed_next);
        const bdd w = q.winning();
        const bool c = q.standard_initial(w), r = q.robotics_initial(w);
        out << "With a non-strict implication,\n";
        out << (c && !classical[15] ? "- the specification becomes realizable in the non-robotics semantics,\n"
                                    : "- nothing changes in the non-robotics semantics,\n");
        out << (r && !robotics[15] ? "- and the specification becomes realizable in the robotics semantics.\n\n"
                                   : "- and nothing changes in the robotics semantics, either.\n\n");
    }

    p.env_trans = env_trans;
    p.sys_trans = sys_trans;
    if (!classical[10]) {
        // The environment drives the system into a dead end: E_{k+1} = E_k | exists x'.
        // rho_e & forall y'. (!rho_s | E_k'), until it meets the initial condition.
        bdd e = bddfalse, before = bddtrue;
        int round = 0, found = -1;
        while (e != before && found == -1) {
            before = e;
            e |= bdd_appex(env_trans, bdd_appall(sys_trans, p.prime(e), bddop_imp, p.cube_next_out), bddop_and,
                           p.cube_next_in);
            ++round;
            const bdd some_input = bdd_exist(bdd_forall((!g.sys_init) | (g.env_init & e), p.cube_cur_out), p.cube_cur_in);
            if (some_input == bddtrue) found = round;
        }
        if (found > -1) {
            out << "Note that with only the safety assumptions and guarantees, the environment can falsify the system's "
                   "specification within " << found << " steps.\n";
            if ((g.env_init & g.sys_init & e) == bddfalse)
                out << "However, there is no corresponding strategy that starts from a position that satisfies all "
                       "initialization constraints\n";
        } else {
            out << "Note that with only the safety assumptions and guarantees, the environment can't falsify the system's "
                   "specification.\n";
        }
    } else {
        // The system drives the environment into a dead end: A_{k+1} = A_k | cpre(A_k').
        bdd a = bddfalse, before = bddtrue;
        int round = 0, found = -1;
        while (a != before) {
            before = a;
            a |= p.cpre(p.prime(a));
            ++round;
            if (found == -1 && p.standard_initial(a)) found = round;
        }
        if (found > -1)
            out << "Note that with only the safety assumptions and guarantees, the system can falsify the environment's "
                   "specification within " << found << " steps.\n";
        else
            out << "Note that with only the safety assumptions and guarantees, the system can't falsify the environment's "
                   "specification.\n";
    }
}

}  // namespace gk
