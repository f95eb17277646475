// The symbolic game (see game.hpp).
#include "game.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace gk {
namespace {

bool g_verbose = false;

/// BuDDy reports errors (e.g. out of memory) through this hook: one line, exit status 1.
void bdd_error_handler(int code) {
    std::fprintf(stderr, "slugs: error: BDD package: %s\n", bdd_errstring(code));
    std::exit(1);
}

void gbc_handler(int pre, bddGbcStat* s) {
    if (g_verbose && !pre)
        std::fprintf(stderr, "[bdd] garbage collection #%d: %d nodes, %d free, %ld ms\n", s->num, s->nodes,
                     s->freenodes, static_cast<long>(s->time * 1000 / CLOCKS_PER_SEC));
}

void resize_handler(int oldsize, int newsize) {
    if (g_verbose) std::fprintf(stderr, "[bdd] node table %d -> %d\n", oldsize, newsize);
}

void reorder_handler(int pre) {
    if (g_verbose) std::fprintf(stderr, "[bdd] reordering %s (%d nodes)\n", pre ? "starts" : "done", bdd_getnodenum());
}

/// Balanced conjunction of the lines of a section (keeps intermediate BDDs small when
/// lines constrain different variables).
bdd conjoin(std::vector<bdd> parts) {
    if (parts.empty()) return bddtrue;
    while (parts.size() > 1) {
        std::vector<bdd> next;
        for (size_t i = 0; i + 1 < parts.size(); i += 2) next.push_back(parts[i] & parts[i + 1]);
        if (parts.size() % 2) next.push_back(parts.back());
        parts.swap(next);
    }
    return parts[0];
}

}  // namespace

Game::Game(const Spec& s, const BddOptions& opts)
    : spec(s), n_in(static_cast<int>(s.inputs.size())), n_out(static_cast<int>(s.outputs.size())) {
    g_verbose = opts.verbose;
    // Node table: BuDDy grows it on demand; start from a size proportional to the formula
    // text so that big specifications do not spend their first seconds resizing.
    long formula_nodes = static_cast<long>(s.nodes.size());
    int init_nodes = static_cast<int>(std::min<long>(std::max<long>(1L << 18, formula_nodes * 4), 1L << 23));
    bdd_init(init_nodes, init_nodes / 4);
    bdd_error_hook(bdd_error_handler);
    bdd_gbc_hook(gbc_handler);
    bdd_resize_hook(resize_handler);
    bdd_reorder_hook(reorder_handler);
    bdd_setmaxincrease(1 << 22);
    bdd_setminfreenodes(30);
    bdd_setcacheratio(4);
    int nbits = s.num_bits();
    bdd_setvarnum(std::max(2, 2 * nbits));

    // Dynamic reordering: sifting over blocks {x, x'}; inside a block the order is fixed,
    // so x stays directly above x'.
    for (int b = 0; b < nbits; ++b) bdd_intaddvarblock(cur_var(b), next_var(b), BDD_REORDER_FIXED);
    if (opts.reorder) {
        bdd_autoreorder(BDD_REORDER_SIFT);
        bdd_reorder_verbose(0);
    } else {
        bdd_autoreorder(BDD_REORDER_NONE);
    }

    // Renamings x <-> x'.
    to_next_ = bdd_newpair();
    to_cur_ = bdd_newpair();
    for (int b = 0; b < nbits; ++b) {
        bdd_setpair(to_next_, cur_var(b), next_var(b));
        bdd_setpair(to_cur_, next_var(b), cur_var(b));
    }

    std::vector<int> vin, vout, vin2, vout2;
    for (int b = 0; b < nbits; ++b) {
        (b < n_in ? vin : vout).push_back(cur_var(b));
        (b < n_in ? vin2 : vout2).push_back(next_var(b));
    }
    cube_cur_in = bdd_makeset(vin.data(), static_cast<int>(vin.size()));
    cube_cur_out = bdd_makeset(vout.data(), static_cast<int>(vout.size()));
    cube_next_in = bdd_makeset(vin2.data(), static_cast<int>(vin2.size()));
    cube_next_out = bdd_makeset(vout2.data(), static_cast<int>(vout2.size()));
    cube_cur = cube_cur_in & cube_cur_out;
    cube_next = cube_next_in & cube_next_out;

    // Translate the formula DAG node by node (children precede parents).
    std::vector<bdd> node_bdds(s.nodes.size());
    for (size_t k = 0; k < s.nodes.size(); ++k) {
        const FormulaNode& n = s.nodes[k];
        switch (n.op) {
            case FormulaNode::FALSE_: node_bdds[k] = bddfalse; break;
            case FormulaNode::TRUE_: node_bdds[k] = bddtrue; break;
            case FormulaNode::VAR: node_bdds[k] = bdd_ithvar(n.primed ? next_var(n.a) : cur_var(n.a)); break;
            case FormulaNode::NOT: node_bdds[k] = !node_bdds[n.a]; break;
            case FormulaNode::AND: node_bdds[k] = node_bdds[n.a] & node_bdds[n.b]; break;
            case FormulaNode::OR: node_bdds[k] = node_bdds[n.a] | node_bdds[n.b]; break;
            case FormulaNode::XOR: node_bdds[k] = node_bdds[n.a] ^ node_bdds[n.b]; break;
        }
    }
    env_init = translate_section(node_bdds, ENV_INIT);
    sys_init = translate_section(node_bdds, SYS_INIT);
    env_trans = translate_section(node_bdds, ENV_TRANS);
    sys_trans = translate_section(node_bdds, SYS_TRANS);
    for (int r : s.formulas[ENV_LIVENESS]) env_goals.push_back(node_bdds[r]);
    for (int r : s.formulas[SYS_LIVENESS]) sys_goals.push_back(node_bdds[r]);
    if (env_goals.empty()) env_goals.push_back(bddtrue);
    if (sys_goals.empty()) sys_goals.push_back(bddtrue);
    node_bdds.clear();
    node_bdds.shrink_to_fit();
    // One sifting pass now that the transition relations exist: the declaration order is
    // often poor for them (on the paper's coarse spec it shrinks rho_s 15-fold).
    if (opts.reorder) {
        bdd_reorder(BDD_REORDER_SIFT);
        if (g_verbose) std::fprintf(stderr, "[bdd] after sifting: rho_e %d, rho_s %d nodes\n", bdd_nodecount(env_trans), bdd_nodecount(sys_trans));
    }

}

Game::~Game() {
    env_init = sys_init = env_trans = sys_trans = bddfalse;
    env_goals.clear();
    sys_goals.clear();
    cube_cur_in = cube_cur_out = cube_cur = cube_next_in = cube_next_out = cube_next = bddfalse;
    bdd_freepair(to_next_);
    bdd_freepair(to_cur_);
    bdd_done();
}

bdd Game::translate_section(const std::vector<bdd>& node_bdds, Section s) const {
    std::vector<bdd> parts;
    for (int r : spec.formulas[s]) parts.push_back(node_bdds[r]);
    return conjoin(parts);
}

}  // namespace gk
