// The plain GR(1) game of the analyses (see plain_game.hpp).
#include "plain_game.hpp"

#include <stdexcept>

namespace gk {
namespace {

bdd cube_of_vars(const std::vector<int>& vars) {
    std::vector<int> v(vars);
    return v.empty() ? bddtrue : bdd_makeset(v.data(), static_cast<int>(v.size()));
}

}  // namespace

PlainGame::PlainGame(const Game& g, int extra_outputs) {
    if (extra_outputs < 0) throw std::invalid_argument("PlainGame: negative number of extra outputs");
    const int n = g.spec.num_bits();
    num_bits = n + extra_outputs;
    if (2 * num_bits > bdd_varnum()) bdd_extvarnum(2 * num_bits - bdd_varnum());
    env_init = g.env_init;
    sys_init = g.sys_init;
    env_trans = g.env_trans();
    sys_trans = g.sys_trans;
    env_goals = g.env_goals;
    sys_goals = g.sys_goals;
    std::vector<int> cin, cout, nin, nout;
    for (int b = 0; b < num_bits; ++b) {
        const bool input = b < n && g.spec.is_input(b);
        (input ? cin : cout).push_back(cur_var(b));
        (input ? nin : nout).push_back(next_var(b));
    }
    cube_cur_in = cube_of_vars(cin);
    cube_cur_out = cube_of_vars(cout);
    cube_next_in = cube_of_vars(nin);
    cube_next_out = cube_of_vars(nout);
    cube_cur = cube_cur_in & cube_cur_out;
    to_next_ = bdd_newpair();
    to_cur_ = bdd_newpair();
    for (int b = 0; b < num_bits; ++b) {
        bdd_setpair(to_next_, cur_var(b), next_var(b));
        bdd_setpair(to_cur_, next_var(b), cur_var(b));
    }
}

PlainGame::~PlainGame() {
    bdd_freepair(to_next_);
    bdd_freepair(to_cur_);
}

bdd PlainGame::cpre(const bdd& transitions) const {
    const bdd some_output = bdd_appex(sys_trans, transitions, bddop_and, cube_next_out);
    return bdd_appall(env_trans, some_output, bddop_imp, cube_next_in);
}

bdd PlainGame::winning() const { return reactive_distances(*this).winning; }

bool PlainGame::standard_initial(const bdd& w) const {
    const bdd some_output = bdd_appex(sys_init, w, bddop_and, cube_cur_out);
    return bdd_appall(env_init, some_output, bddop_imp, cube_cur_in) == bddtrue;
}

bool PlainGame::robotics_initial(const bdd& w) const { return bdd_imp(env_init & sys_init, w) == bddtrue; }

ReactiveDistances reactive_distances(const PlainGame& p) {
    ReactiveDistances out;
    std::vector<bdd> not_env_goal;
    for (const bdd& e : p.env_goals) not_env_goal.push_back(!e);
    bdd z = bddtrue;
    for (;;) {
        out.distance.assign(p.sys_goals.size(), {});
        out.paths.assign(p.sys_goals.size(), {});
        bdd next_z = bddtrue;
        const bdd z_next = p.prime(z);
        for (size_t j = 0; j < p.sys_goals.size(); ++j) {
            // live: the transitions that fulfil goal j into Z, or step into the current Y.
            bdd live = p.sys_goals[j] & z_next;
            bdd y = bddfalse;
            for (;;) {
                live |= p.prime(y);
                bdd new_y = y, found = bddfalse;
                for (const bdd& not_goal : not_env_goal) {
                    // nu X. cpre(live | (!J^e_i & X')), from TRUE.
                    bdd x = bddtrue, paths;
                    for (;;) {
                        paths = p.sys_trans & (live | (p.prime(x) & not_goal));
                        const bdd next_x = bdd_appall(p.env_trans, bdd_exist(paths, p.cube_next_out), bddop_imp,
                                                      p.cube_next_in);
                        if (next_x == x) break;
                        x = next_x;
                    }
                    new_y |= x;
                    found |= paths;
                }
                const bool done = new_y == y;
                y = new_y;
                out.distance[j].push_back(y);
                out.paths[j].push_back(found);
                if (done) break;
            }
            next_z &= y;
        }
        if (next_z == z) break;
        z = next_z;
    }
    out.winning = z;
    return out;
}

}  // namespace gk
