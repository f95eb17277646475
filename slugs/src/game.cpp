// The symbolic game (see game.hpp).
#include "game.hpp"

#include "order.hpp"
#include "resources.hpp"

#include <algorithm>
#include <functional>
#include <iterator>
#include <map>
#include <cstdio>
#include <ctime>

namespace gk {

VariableLayout g_layout;

void set_variable_layout(const std::vector<int>& bit_order) {
    g_layout.bit_of_block = bit_order;
    g_layout.block_of_bit.assign(bit_order.size(), 0);
    for (size_t p = 0; p < bit_order.size(); ++p) g_layout.block_of_bit[static_cast<size_t>(bit_order[p])] = static_cast<int>(p);
}

namespace {

bool g_verbose = false;

long g_live_after_gbc = 0;  // live nodes after the last garbage collection

void gbc_handler(int pre, bddGbcStat* s) {
    if (!pre) g_live_after_gbc = static_cast<long>(s->nodes) - s->freenodes;
    if (!pre) check_after_gc(s->nodes, s->freenodes);
    if (g_verbose && !pre)
        std::fprintf(stderr, "[bdd] garbage collection #%d: %d nodes, %d free, %ld ms\n", s->num, s->nodes,
                     s->freenodes, static_cast<long>(s->time * 1000 / CLOCKS_PER_SEC));
}

/// BuDDy grows the node table when a garbage collection leaves less than this share free
/// (percent).
constexpr int kMinFreeNodes = 30;
/// Eager growth of a large table: once BuDDy has grown the node table to kEagerFrom nodes,
/// every later collection grows it again, whatever it frees, until it holds kEagerTo nodes;
/// from there on the 30% rule again. Why: every garbage collection empties BuDDy's operator
/// caches (bdd_gbc resets them), and a table of 1M nodes that a collection leaves 75-90%
/// free is collected every million nodes produced, several times per cpre on the paper's
/// fine spec, so no cached result outlived one cluster of the universal step. With the
/// table at 4M nodes the fine spec takes 0.58 of the CPU time for 235 MB of peak memory
/// (SLUGS: 298 MB; 2M nodes: 0.70, 120 MB); docs/slugs.md, eighth round. Games that
/// never need kEagerFrom nodes (every other heavy corpus spec) keep the 30% rule and their
/// memory. (BuDDy rounds each size to a prime: 1,048,573 doubles twice to about 4.19M.)
constexpr long kEagerFrom = 1000000;
constexpr long kEagerTo = 4000000;

void resize_handler(int oldsize, int newsize) {
    note_table_resize(oldsize, newsize);
    // (At a --max-memory bound BuDDy "grows" the table to its own size: back to the 30% rule.)
    const bool eager = newsize >= kEagerFrom && newsize < kEagerTo && newsize > oldsize;
    bdd_setminfreenodes(eager ? 100 : kMinFreeNodes);
    if (g_verbose) std::fprintf(stderr, "[bdd] node table %d -> %d\n", oldsize, newsize);
}

/// BuDDy's count of nodes ever produced (operations and reordering): the work measure of
/// Game::checkpoint.
long produced_now() {
    bddStat st;
    bdd_stats(&st);
    return st.produced;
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
    // Node table: BuDDy grows it on demand (when a garbage collection leaves less than 30%
    // free). Start small: a table sized from the formula (4 nodes per formula node, up to
    // 8M) only filled with garbage before the first collection, at the same speed: 276 MB
    // peak on the authors' two-obstacle spec against 54 MB from 2^18 nodes (docs/slugs.md).
    long formula_nodes = static_cast<long>(s.nodes.size());
    long init_nodes = std::min<long>(std::max<long>(1L << 16, formula_nodes * 4), 1L << 18);
    const long max_nodes = opts.limit.max_nodes();
    if (max_nodes > 0) init_nodes = std::min(init_nodes, max_nodes);
    set_phase("allocating the BDD node table");
    install_bdd_error_handler(opts.limit);
    // bdd_init reports a failed allocation only through its result (no handler yet).
    if (bdd_init(static_cast<int>(init_nodes), static_cast<int>(init_nodes / kCacheRatio)) < 0) out_of_memory(init_nodes, false);
    install_bdd_error_handler(opts.limit);
    // (BuDDy rounds the table up to a prime, possibly just above the bound, and wants the
    // bound above the table.)
    if (max_nodes > 0) bdd_setmaxnodenum(static_cast<int>(std::max<long>(max_nodes, bdd_getallocnum() + 1L)));
    bdd_gbc_hook(gbc_handler);
    bdd_resize_hook(resize_handler);
    bdd_reorder_hook(reorder_handler);
    bdd_setmaxincrease(1 << 22);
    bdd_setminfreenodes(kMinFreeNodes);
    bdd_setcacheratio(kCacheRatio);
    int nbits = s.num_bits();
    set_variable_layout(initial_bit_order(s));
    if (g_verbose) {
        // The bits whose place the initial order moved (order.hpp), top first.
        std::string moved;
        for (int p = 0; p < nbits; ++p)
            if (g_layout.bit_of_block[static_cast<size_t>(p)] != p) moved += " " + s.bit_name(g_layout.bit_of_block[static_cast<size_t>(p)]);
        std::fprintf(stderr, "[bdd] initial order: %s\n", moved.empty() ? "the bits' numbering" : ("coordinates interleaved, moved:" + moved).c_str());
    }
    bdd_setvarnum(std::max(2, 2 * nbits));

    // Dynamic reordering: sifting over blocks {x, x'}; inside a block the order is fixed,
    // so x stays directly above x'.
    for (int b = 0; b < nbits; ++b) bdd_intaddvarblock(cur_var(b), next_var(b), BDD_REORDER_FIXED);
    // BuDDy's own trigger (on node-table growth) fires too late to help the first outer
    // iteration, so reordering is driven by Game::checkpoint() instead.
    bdd_autoreorder(BDD_REORDER_NONE);
    bdd_reorder_verbose(0);
    reorder_ = opts.reorder;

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

    set_phase("building the BDDs of the specification");
    const double t_start = cpu_seconds();
    {
        std::vector<std::vector<bdd>> lines = translate_lines(s);
        if (g_verbose) std::fprintf(stderr, "[bdd] %.2f s cpu: formula DAG translated (%.2f s), %d live nodes\n", cpu_seconds(), cpu_seconds() - t_start, bdd_getnodenum());
        env_init = conjoin(lines[ENV_INIT]);
        sys_init = conjoin(lines[SYS_INIT]);
        env_ = EnvClusters(lines[ENV_TRANS], n_in);
        env_range = unprime(env_.image(cube_cur & cube_next_out));
        sys_trans = conjoin(lines[SYS_TRANS]);
        env_goals = lines[ENV_LIVENESS];
        sys_goals = lines[SYS_LIVENESS];
        if (env_goals.empty()) env_goals.push_back(bddtrue);
        if (sys_goals.empty()) sys_goals.push_back(bddtrue);
    }  // the line BDDs die here: only the conjunctions are kept
    // One sifting pass now that the transition relations exist: the declaration order is
    // often poor for them (on the paper's coarse spec it shrinks rho_s 15-fold).
    if (g_verbose) std::fprintf(stderr, "[bdd] %.2f s cpu: sections conjoined, %d live nodes\n", cpu_seconds(), bdd_getnodenum());
    if (opts.reorder) {
        const double t_sift = cpu_seconds();
        const long p_sift = produced_now();
        set_phase("sifting the variable order");
        bdd_reorder(BDD_REORDER_SIFT);
        // The fixpoint's first checkpoint knows this sifting just happened (without this
        // it sifted the same order again at once: 21 s on the two-obstacle spec).
        last_work_end_ = produced_now();
        last_sift_work_ = last_work_end_ - p_sift;
        if (g_verbose) std::fprintf(stderr, "[bdd] %.2f s cpu: sifted in %.2f s (%ld nodes produced)\n", cpu_seconds(), cpu_seconds() - t_sift, last_sift_work_);
        if (g_verbose) {
            std::fprintf(stderr, "[bdd] after sifting: rho_e clusters");
            for (int n : env_.node_counts()) std::fprintf(stderr, " %d", n);
            std::fprintf(stderr, ", rho_s %d nodes\n", bdd_nodecount(sys_trans));
        }
    }
    bdd_gbc();
    reorder_threshold_ = std::max(4 * g_live_after_gbc, 100000L);

}

void Game::checkpoint(bool force) {
    if (!reorder_) return;
    // Work is counted in BDD nodes produced (bddStat.produced: every node BuDDy creates,
    // by an operation or by a sifting), not in CPU seconds, so that when the order is
    // sifted, and with it every later BDD size and the run time, is the same on every run
    // and machine (with a CPU-time trigger the fine spec spread 90-123 s CPU at one load).
    // Sift when asked, or when the live nodes have doubled or kSiftFloor nodes of work
    // have passed, but only after kSiftRatio times the nodes the last sifting produced:
    // a sifting produces a node in about a third of the CPU time an operation does
    // (measured on evasion-32 and the fine spec: 0.36-0.46 against 0.9-1.4 us), so this
    // keeps reordering near a tenth of the CPU time, as the time trigger did. The best
    // order drifts as the fixpoint iterates change: on basicEvasion a stale order makes
    // each cpre 5-10x slower.
    const long p_now = produced_now();
    const long work = p_now - last_work_end_;
    const double budget = kSiftRatio * static_cast<double>(last_sift_work_);
    const bool grown = g_live_after_gbc > reorder_threshold_;
    const bool due = static_cast<double>(work) > std::max(budget, static_cast<double>(kSiftFloor));
    if (!force && (static_cast<double>(work) < budget || (!grown && !due))) return;
    const double t0 = g_verbose ? cpu_seconds() : 0;
    const std::string phase = current_phase();
    set_phase("sifting the variable order (during " + phase + ")");
    bdd_reorder(BDD_REORDER_SIFT);
    set_phase(phase);
    bdd_gbc();
    ++reorderings;
    last_work_end_ = produced_now();
    last_sift_work_ = last_work_end_ - p_now;
    reorder_threshold_ = std::max({2 * g_live_after_gbc, reorder_threshold_, 100000L});
    if (g_verbose)
        std::fprintf(stderr, "[bdd] %.2f s cpu: reordered in %.3f s (%ld nodes produced, %ld since the last sifting): %ld live nodes\n",
                     cpu_seconds(), cpu_seconds() - t0,
                     last_sift_work_, work, g_live_after_gbc);
}

Game::~Game() {
    env_init = sys_init = sys_trans = env_range = bddfalse;
    env_.clear();
    env_goals.clear();
    sys_goals.clear();
    cube_cur_in = cube_cur_out = cube_cur = cube_next_in = cube_next_out = cube_next = bddfalse;
    bdd_freepair(to_next_);
    bdd_freepair(to_cur_);
    bdd_done();
}

std::vector<bdd> translate_nodes(const Spec& s, size_t count, const std::vector<char>* only) {
    std::vector<bdd> node(count);
    for (size_t k = 0; k < count; ++k) {
        if (only && !(*only)[k]) continue;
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
    return node;
}

std::vector<std::vector<bdd>> translate_lines(const Spec& s) {
    const std::vector<bdd> node = translate_nodes(s, s.nodes.size());
    std::vector<std::vector<bdd>> out(NUM_FORMULA_SECTIONS);
    for (int sec = 0; sec < NUM_FORMULA_SECTIONS; ++sec)
        for (int r : s.formulas[sec]) out[sec].push_back(node[r]);
    return out;
}

EnvClusters::EnvClusters(const std::vector<bdd>& lines, int n_in) {
    // Primed inputs of each line, and the components of "shares a primed input".
    std::vector<int> parent(n_in);
    for (int b = 0; b < n_in; ++b) parent[b] = b;
    std::function<int(int)> find = [&](int b) { return parent[b] == b ? b : parent[b] = find(parent[b]); };
    std::vector<std::vector<int>> primed_of(lines.size());
    for (size_t l = 0; l < lines.size(); ++l) {
        for (bdd c = bdd_support(lines[l]); c != bddtrue && c != bddfalse; c = bdd_high(c)) {
            int v = bdd_var(c);
            if (is_next_var(v) && bit_of_var(v) < n_in) primed_of[l].push_back(bit_of_var(v));
        }
        std::sort(primed_of[l].begin(), primed_of[l].end());
        for (size_t t = 1; t < primed_of[l].size(); ++t) parent[find(primed_of[l][t])] = find(primed_of[l][0]);
    }
    auto subset = [](const std::vector<int>& a, const std::vector<int>& b) {
        return std::includes(b.begin(), b.end(), a.begin(), a.end());
    };
    // Within a component, the maximal primed supports (no strict subset of another line's).
    // A component with one maximal support is one cluster. With several (on our two-obstacle
    // specs: {obstacle', robot'} and {forklift', robot'}, joined only through the robot's
    // next cell), each maximal support is a cluster of its own with the lines it contains,
    // and the lines contained in several (the robot's move, over robot' alone) form one
    // more cluster; the schedule below then quantifies each obstacle's primed bits at its
    // own cluster and the shared ones at the outermost cluster that mentions them.
    std::map<int, std::vector<size_t>> comp_lines;  // component root -> lines
    std::vector<size_t> current_lines;
    for (size_t l = 0; l < lines.size(); ++l)
        (primed_of[l].empty() ? current_lines : comp_lines[find(primed_of[l][0])]).push_back(l);
    struct Cluster {
        bdd f;
        std::vector<int> bits;  // primed input bits (input indices) the lines mention
        int comp;
    };
    std::vector<Cluster> clusters;
    int comp_index = 0;
    for (auto& kv : comp_lines) {
        const std::vector<size_t>& ls = kv.second;
        std::vector<std::vector<int>> maximal;
        for (size_t l : ls) {
            bool is_max = true;
            for (size_t m : ls)
                if (primed_of[m] != primed_of[l] && subset(primed_of[l], primed_of[m])) { is_max = false; break; }
            if (is_max && std::find(maximal.begin(), maximal.end(), primed_of[l]) == maximal.end()) maximal.push_back(primed_of[l]);
        }
        if (maximal.size() < 2) maximal.clear();
        // group g < maximal.size(): lines inside maximal[g] only; group maximal.size(): the rest
        std::vector<std::vector<bdd>> parts(maximal.size() + 1);
        std::vector<std::vector<int>> bits(maximal.size() + 1);
        for (size_t l : ls) {
            size_t g = maximal.size(), hits = 0;
            for (size_t m = 0; m < maximal.size(); ++m)
                if (subset(primed_of[l], maximal[m])) g = m, ++hits;
            if (hits != 1) g = maximal.size();
            parts[g].push_back(lines[l]);
            std::vector<int> u;
            std::set_union(bits[g].begin(), bits[g].end(), primed_of[l].begin(), primed_of[l].end(), std::back_inserter(u));
            bits[g].swap(u);
        }
        for (size_t g = 0; g < parts.size(); ++g)
            if (!parts[g].empty()) clusters.push_back({conjoin(parts[g]), bits[g], comp_index});
        ++comp_index;
    }
    std::vector<bool> used(n_in, false);
    for (const Cluster& c : clusters)
        for (int b : c.bits) used[b] = true;
    std::vector<int> free_vars;
    for (int b = 0; b < n_in; ++b)
        if (!used[b]) free_vars.push_back(next_var(b));
    bdd current_only = conjoin([&] {
        std::vector<bdd> v;
        for (size_t l : current_lines) v.push_back(lines[l]);
        return v;
    }());
    if (clusters.empty()) clusters.push_back({bddtrue, {}, 0});
    // Quantification schedule (innermost first): forall x'. (C_1 & ... & C_n -> M) =
    // forall Q_1. (C_1 -> ... forall Q_n. (C_n -> M)) when Q_k holds the primed bits that
    // C_k mentions and no outer C_l (l < k) does. Greedy: the next innermost cluster is the
    // smallest of those that can quantify some bit of their own (mentioned by no other
    // remaining cluster), else the smallest; ties go to the later cluster. With disjoint
    // clusters this is "largest outermost", as before.
    std::vector<int> count(clusters.size());
    for (size_t c = 0; c < clusters.size(); ++c) count[c] = bdd_nodecount(clusters[c].f);
    std::vector<size_t> inner_first;
    std::vector<std::vector<int>> inner_cubes;
    std::vector<bool> placed(clusters.size(), false);
    for (size_t step = 0; step < clusters.size(); ++step) {
        std::vector<int> mentioned(n_in, 0);  // by remaining clusters
        for (size_t c = 0; c < clusters.size(); ++c)
            if (!placed[c])
                for (int b : clusters[c].bits) ++mentioned[b];
        long best = -1;
        bool best_own = false;
        for (size_t c = 0; c < clusters.size(); ++c) {
            if (placed[c]) continue;
            bool own = false;
            for (int b : clusters[c].bits) own = own || mentioned[b] == 1;
            if (best < 0 || (own && !best_own) || (own == best_own && count[c] <= count[best])) best = static_cast<long>(c), best_own = own;
        }
        placed[best] = true;
        std::vector<int> q;
        for (int b : clusters[best].bits)
            if (mentioned[b] == 1) q.push_back(next_var(b));
        inner_first.push_back(static_cast<size_t>(best));
        inner_cubes.push_back(q);
    }
    inner_cubes.front().insert(inner_cubes.front().end(), free_vars.begin(), free_vars.end());
    for (size_t k = inner_first.size(); k-- > 0;) {
        Cluster& c = clusters[inner_first[k]];
        parts_.push_back(k + 1 == inner_first.size() ? c.f & current_only : c.f);
        cubes_.push_back(bdd_makeset(inner_cubes[k].data(), static_cast<int>(inner_cubes[k].size())));
        comps_.push_back(c.comp);
    }
}

bdd EnvClusters::forall(const bdd& m) const {
    bdd r = m;
    for (size_t k = parts_.size(); k-- > 0;) r = bdd_appall(parts_[k], r, bddop_imp, cubes_[k]);
    return r;
}

bdd EnvClusters::exists(const bdd& m) const {
    bdd r = m;
    for (size_t k = parts_.size(); k-- > 0;) r = bdd_appex(parts_[k], r, bddop_and, cubes_[k]);
    return r;
}

bdd EnvClusters::at(const bdd& here) const {
    bdd r = bddtrue;
    for (const bdd& c : parts_) {
        r &= bdd_restrict(c, here);
        if (r == bddfalse) break;
    }
    return r;
}

bdd EnvClusters::image(const bdd& unprimed) const {
    // Clusters of one component share primed bits: conjoin them before quantifying, so
    // that the image is what it was before the split.
    std::map<int, bdd> comp;
    for (size_t k = 0; k < parts_.size(); ++k) {
        auto it = comp.find(comps_[k]);
        if (it == comp.end()) comp.emplace(comps_[k], parts_[k]);
        else it->second &= parts_[k];
    }
    bdd r = bddtrue;
    for (const auto& kv : comp) r &= bdd_exist(kv.second, unprimed);
    return r;
}

bdd EnvClusters::conjunction() const {
    bdd r = bddtrue;
    for (const bdd& c : parts_) r &= c;
    return r;
}

std::vector<int> EnvClusters::node_counts() const {
    std::vector<int> out;
    for (const bdd& c : parts_) out.push_back(bdd_nodecount(c));
    return out;
}

FusedCpre::FusedCpre(const Game& g, const bdd& trans, bool verbose) {
    constexpr int kMaxDepth = 100;
    const std::vector<bdd>& parts = g.env_clusters_of().parts();
    const std::vector<bdd>& cubes = g.env_clusters_of().cubes();
    const size_t n = parts.size();
    // The primed inputs each cluster mentions, and how many clusters mention each.
    std::vector<std::vector<int>> primed(n);
    std::vector<int> users(g.n_in, 0);
    for (size_t k = 0; k < n; ++k)
        for (bdd c = bdd_support(parts[k]); c != bddtrue && c != bddfalse; c = bdd_high(c)) {
            const int v = bdd_var(c);
            if (is_next_var(v) && bit_of_var(v) < g.n_in) primed[k].push_back(v), ++users[bit_of_var(v)];
        }
    std::vector<int> unused;
    for (int b = 0; b < g.n_in; ++b)
        if (!users[b]) unused.push_back(next_var(b));
    const bdd has_move = bdd_exist(trans, g.cube_next);  // (x, y): B has some move
    // Candidates: clusters that are components of their own. Per candidate, the states where
    // it allows exactly one value (single), several (multi) or none.
    std::vector<bool> candidate(n, false), fused(n, false);
    std::vector<bdd> single(n), multi(n), none(n), own(n);
    for (size_t k = 0; k < n; ++k) {
        bool alone = !primed[k].empty();
        for (int v : primed[k]) alone = alone && users[bit_of_var(v)] == 1;
        if (!alone) continue;
        candidate[k] = true;
        own[k] = bdd_makeset(primed[k].data(), static_cast<int>(primed[k].size()));
        const bdd some = bdd_exist(parts[k], own[k]);
        bdd several = bddfalse;  // two values differ in some bit: both values of that bit are allowed
        for (int v : primed[k])
            several |= bdd_exist(parts[k] & bdd_ithvar(v), own[k]) & bdd_exist(parts[k] & bdd_nithvar(v), own[k]);
        none[k] = !some;
        multi[k] = several;
        single[k] = some & !several;
        candidate[k] = (single[k] & has_move) != bddfalse;  // (nondeterministic clusters: nothing to fuse)
    }
    if (std::find(candidate.begin(), candidate.end(), true) == candidate.end()) return;
    // N, the reachable states: the least set that holds the initial states and the successors
    // of its states, by a breadth-first search under an over-approximation of rho_e & B (the
    // candidates conjoined with B, the other clusters' images taken one by one); none (no
    // fusion) if that takes more than kMaxDepth steps.
    bdd succ_rel = trans;
    for (size_t k = 0; k < n; ++k)
        if (candidate[k]) succ_rel &= parts[k];
    auto image = [&](const bdd& from) {
        bdd img = g.unprime(bdd_appex(from, succ_rel, bddop_and, g.cube_cur));
        for (size_t k = 0; k < n; ++k)
            if (!candidate[k]) img &= g.unprime(bdd_appex(from, parts[k], bddop_and, g.cube_cur));
        return img;
    };
    const bdd init = g.env_init & g.sys_init;
    bdd needed = init, frontier = init;
    int depth = 0;
    for (; frontier != bddfalse && depth < kMaxDepth; ++depth) {
        frontier = image(frontier) & !needed;
        needed |= frontier;
    }
    const bool converged = frontier == bddfalse;
    succ_rel = frontier = bddfalse;
    if (verbose) std::fprintf(stderr, "[gr1] fused cpre: %s after %d steps, %.4g states, %d nodes\n", converged ? "reachable states" : "no reachable set", depth, bdd_satcount(needed), bdd_nodecount(needed));
    if (!converged) return;
    reachable_ = needed;
    const bdd no_output = !bdd_exist(trans, g.cube_next_out);  // (x, y, x'): B has no move
    for (size_t k = 0; k < n; ++k) {
        if (!candidate[k]) continue;
        // (Multi-valued states where some value leaves B without a move need no old form.)
        const bdd lost = bdd_appex(parts[k], no_output, bddop_and, own[k]);
        const double s_single = bdd_satcount(single[k] & has_move & needed), s_multi = bdd_satcount(multi[k] & has_move & needed & !lost);
        fused[k] = 16 * s_multi < s_single;
        if (verbose)
            std::fprintf(stderr, "[gr1] rho_e cluster %zu (%d nodes): single-valued on %.4g, multi-valued on %.4g reachable states with moves: %s\n", k,
                         bdd_nodecount(parts[k]), s_single, s_multi, fused[k] ? "fused into the relational product" : "not fused");
        active_ = active_ || fused[k];
    }
    if (!active_) return;

    bdd all_single = bddtrue, c_f = bddtrue, q_f = bddtrue;
    no_value_ = bddfalse;
    for (size_t k = 0; k < n; ++k)
        if (fused[k]) all_single &= single[k], no_value_ |= none[k], c_f &= parts[k], q_f &= own[k];
    // Multi-valued states where some value of Q_F leaves B without a move are lost for the
    // system whatever the target (forall Q_F. (C_F -> FALSE) there): cpre() is FALSE there
    // without the old form. The rest of the multi-valued states: exact on N, TRUE elsewhere.
    const bdd lost = bdd_appex(c_f, no_output, bddop_and, q_f);  // (x, y, other x')
    const bdd multi_states = has_move & !lost & !(all_single | no_value_);
    multi_ = multi_states & needed;
    unread_ = multi_states & !needed;
    rel_ = trans & all_single & c_f;
    rel_cube_ = g.cube_next_out & q_f;
    multi_rel_ = trans & multi_;
    cube_next_out_ = g.cube_next_out;
    free_ = bdd_makeset(unused.data(), static_cast<int>(unused.size()));
    for (size_t k = 0; k < n; ++k) {
        if (fused[k]) {
            multi_parts_.push_back(parts[k] & multi_);
            multi_cubes_.push_back(own[k]);
        } else {
            rest_parts_.push_back(parts[k]);
            rest_cubes_.push_back(cubes[k]);
        }
    }
    if (verbose)
        std::fprintf(stderr, "[gr1] fused cpre: B & C_F %d nodes (B %d); multi-valued reachable states %.4g (%d nodes), unreachable %.4g (%d nodes)\n",
                     bdd_nodecount(rel_), bdd_nodecount(trans), bdd_satcount(multi_), bdd_nodecount(multi_), bdd_satcount(unread_),
                     bdd_nodecount(unread_));
}

bdd FusedCpre::cpre(const bdd& t) const {
    // Inside: forall Q_F. (C_F -> exists y'. (B & T')), over x, y and the other primed inputs.
    bdd inner = bdd_appex(rel_, t, bddop_and, rel_cube_) | no_value_ | unread_;
    if (multi_ != bddfalse) {
        // The old form on the multi-valued read states (TRUE elsewhere, since C_k & multi_ is
        // FALSE there).
        bdd m = bdd_appex(multi_rel_, t, bddop_and, cube_next_out_);
        for (size_t k = multi_parts_.size(); k-- > 0;) m = bdd_appall(multi_parts_[k], m, bddop_imp, multi_cubes_[k]);
        inner = (inner | multi_) & m;
    }
    if (free_ != bddtrue) inner = bdd_forall(inner, free_);
    for (size_t k = rest_parts_.size(); k-- > 0;) inner = bdd_appall(rest_parts_[k], inner, bddop_imp, rest_cubes_[k]);
    return inner;
}

}  // namespace gk
