// Explicit strategies from preferred transition sets (see explicit_variants.hpp).
#include "explicit_variants.hpp"

#include <charconv>
#include <cstdint>
#include <deque>
#include <string>
#include <functional>
#include <unordered_map>
#include <vector>

#include "explicit_util.hpp"
#include "symbolic.hpp"

namespace gk {

namespace {

/// Goal pursued after a transition that fulfils the goals marked in `fulfilled`, from rank
/// `j`: past every consecutive fulfilled goal, cyclically, at most one lap.
size_t advance_rank(size_t j, const std::vector<bool>& fulfilled) {
    const size_t n = fulfilled.size();
    size_t r = j;
    for (size_t steps = 0; steps < n && fulfilled[r]; ++steps) r = (r + 1) % n;
    return r;
}

/// Breadth-first numbering of (state, rank) nodes: a node's number is the order in which it
/// was first met (so the lookup structure does not change the output). Looked up in a hash
/// table on (bits, rank), the bits packed into one word when there are at most 64 of them
/// (hashing and comparing a std::vector<bool> was a tenth of the permissive extraction on
/// fastslow_orig); the ordered map of strings it replaces cost a string build and O(log n)
/// string compares per successor.
class NodeTable {
public:
    long intern(const std::vector<bool>& bits, size_t rank) {
        if (bits.size() <= 64) {
            uint64_t word = 0;
            for (bool b : bits) word = word << 1 | (b ? 1u : 0u);
            const auto [it, added] = packed_.try_emplace(Packed{word, rank}, static_cast<long>(nodes_.size()));
            if (added) add(bits, rank);
            return it->second;
        }
        probe_.bits = bits;  // reuses probe_'s storage: no allocation for a node already met
        probe_.rank = rank;
        auto it = index_.find(probe_);
        if (it != index_.end()) return it->second;
        index_.emplace(probe_, static_cast<long>(nodes_.size()));
        return add(bits, rank);
    }
    bool empty() const { return todo_.empty(); }
    long pop() {
        long id = todo_.front();
        todo_.pop_front();
        return id;
    }
    const std::pair<std::vector<bool>, size_t>& node(long id) const { return nodes_[id]; }
    long size() const { return static_cast<long>(nodes_.size()); }

private:
    long add(const std::vector<bool>& bits, size_t rank) {
        const long id = static_cast<long>(nodes_.size());
        nodes_.push_back({bits, rank});
        todo_.push_back(id);
        return id;
    }
    struct Packed {
        uint64_t word;  // bit b of the state is bit (n-1-b) of the word
        size_t rank;
        bool operator==(const Packed& o) const { return word == o.word && rank == o.rank; }
    };
    struct PackedHash {
        size_t operator()(const Packed& k) const {  // a 64-bit mix (splitmix64's finaliser)
            uint64_t z = k.word + 0x9e3779b97f4a7c15ULL * (k.rank + 1);
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
            return static_cast<size_t>(z ^ (z >> 31));
        }
    };
    std::unordered_map<Packed, long, PackedHash> packed_;
    struct Key {
        std::vector<bool> bits;
        size_t rank;
        bool operator==(const Key& o) const { return rank == o.rank && bits == o.bits; }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            return std::hash<std::vector<bool>>()(k.bits) * 1000003u ^ std::hash<size_t>()(k.rank);
        }
    };
    std::unordered_map<Key, long, KeyHash> index_;
    Key probe_;
    std::vector<std::pair<std::vector<bool>, size_t>> nodes_;
    std::deque<long> todo_;
};

}  // namespace

long write_explicit_from_preferred(const Game& g, const PreferredMoves& pm, const ExplicitMode& mode, std::ostream& out) {
    const int nbits = g.spec.num_bits();
    const size_t nj = g.sys_goals.size();
    std::vector<int> cur_vars(nbits), next_in(g.n_in), next_out(g.n_out), next_all(nbits);
    for (int b = 0; b < nbits; ++b) cur_vars[b] = cur_var(b), next_all[b] = next_var(b);
    for (int b = 0; b < g.n_in; ++b) next_in[b] = next_var(b);
    for (int b = 0; b < g.n_out; ++b) next_out[b] = next_var(g.n_in + b);

    // Targets of the preferred sets without rho_s, per goal.
    std::vector<std::vector<bdd>> targets(nj);
    for (size_t j = 0; j < nj; ++j)
        for (const PreferredSet& s : pm.sets[j]) targets[j].push_back(pm.target(g, j, s));

    // With recovery most nodes answer inputs that only the last sets cover, so the search
    // through the sets state by state is replaced by the positional strategies computed
    // once, symbolically (the same relation).
    std::vector<bdd> positional;
    if (mode.recovery && !mode.permissive) positional = positional_strategies(g, pm);

    // Each bit's "name:0" and "name:1" of both text forms (after ", " but for the first
    // bit), made once: the permissive strategy of networks.slugsin writes 230,000 states of
    // 19 bits each.
    std::vector<std::string> label0(nbits), label1(nbits);
    for (int b = 0; b < nbits; ++b) {
        const std::string sep = b ? ", " : "";
        label0[b] = sep + g.spec.bit_name(b) + ":0";
        label1[b] = sep + g.spec.bit_name(b) + ":1";
    }
    std::string line;  // one state's text, written with one call
    auto append_number = [&line](long v) {
        char digits[24];
        const auto end = std::to_chars(digits, digits + sizeof digits, v).ptr;
        line.append(digits, end);
    };

    NodeTable table;
    NodeWalker walker;
    std::vector<bool> fulfilled(nj);  // per successor: the goals its step fulfils
    const bdd init = mode.permissive ? pm.winning
                     : mode.recovery ? pm.winning & g.sys_init
                                     : pm.winning & g.env_init & g.sys_init;
    for_each_assignment(init, cur_vars, [&](const std::vector<bool>& bits) { table.intern(bits, 0); });

    if (mode.json) {
        out << "{\"version\": 0,\n \"slugs\": \"0.0.1\",\n\n \"variables\": [";
        for (int b = 0; b < nbits; ++b) out << (b ? ", " : "") << '"' << json_escape(g.spec.bit_name(b)) << '"';
        out << "],\n\n \"nodes\": {\n";
    }

    while (!table.empty()) {
        const long id = table.pop();
        const std::vector<bool> bits = table.node(id).first;
        const size_t rank = table.node(id).second;
        if (mode.json) {
            out << '"' << id << "\": {\n\t\"rank\": " << rank << ",\n\t\"state\": [";
            for (int b = 0; b < nbits; ++b) out << (b ? ", " : "") << (bits[b] ? 1 : 0);
            out << "],\n\t\"trans\": [";
        } else if (mode.permissive) {
            line.assign("State ");
            append_number(id);
            line += " with rank ";
            append_number(static_cast<long>(rank));
            line += '\n';
            for (int b = 0; b < nbits; ++b) line += bits[b] ? label1[b] : label0[b];
            line += '\n';
        } else {
            line.assign("State ");
            append_number(id);
            line += " with rank ";
            append_number(static_cast<long>(rank));
            line += " -> <";
            for (int b = 0; b < nbits; ++b) line += bits[b] ? label1[b] : label0[b];
            line += ">\n\tWith successors : ";
            out.write(line.data(), static_cast<std::streamsize>(line.size()));
        }

        const bdd here = cube_of(cur_vars, bits);
        bdd moves = bddfalse, covered = bddfalse, env_here = bddfalse;
        if (!positional.empty()) moves = bdd_restrict(positional[rank], here);  // rho_e plays no part
        else {
            env_here = g.env_trans_at(here);                                    // over x'
            const bdd sys_here = bdd_restrict(g.sys_trans, here);               // over x', y'
            // moves considered, and their inputs (the permissive union does not read them)
            const bdd legal = mode.permissive ? bddfalse : mode.recovery ? sys_here : sys_here & env_here;
            const bdd legal_inputs = mode.permissive ? bddfalse : bdd_exist(legal, g.cube_next_out);
            for (const bdd& t : targets[rank]) {
            if (mode.permissive) {
                // Union of the sets up to the first that completes the allowed inputs.
                const bdd m = sys_here & bdd_restrict(t, here);
                moves |= m;
                covered |= bdd_exist(m, g.cube_next_out);
                if (bdd_imp(env_here, covered) == bddtrue) break;
            } else {
                // First set offering a move, input by input.
                const bdd m = legal & !covered & bdd_restrict(t, here);
                if (m == bddfalse) continue;
                moves |= m;
                covered |= bdd_exist(m, g.cube_next_out);
                if (covered == legal_inputs) break;
            }
            }
        }

        // Goal j is fulfilled by the step (x', y') from this state iff sys_goals[j] is TRUE
        // under the state's bits and the step's: read off its nodes by the walker (both sets
        // of bits assigned), with restrictions as the fallback when a goal reads a variable
        // the walker lacks (goals_here: the goals restricted to the state, made on first use).
        // `step`: the successor's bits, x' then y' (the order of a state's bits).
        for (int b = 0; b < nbits; ++b) walker.set(cur_vars[b], bits[b]);
        std::vector<bdd> goals_here;
        auto successor = [&](const std::vector<bool>& step) {
            for (int b = 0; b < nbits; ++b) walker.set(next_all[b], step[b]);
            for (size_t j = 0; j < nj; ++j) {
                bool known = false;
                fulfilled[j] = walker.holds(g.sys_goals[j], known);
                if (!known) {
                    if (goals_here.empty())
                        for (size_t k = 0; k < nj; ++k) goals_here.push_back(bdd_restrict(g.sys_goals[k], here));
                    fulfilled[j] = bdd_restrict(goals_here[j], cube_of(next_all, step)) == bddtrue;
                }
            }
            return table.intern(step, advance_rank(rank, fulfilled));
        };

        if (mode.permissive) {
            // Every allowed move, in lexicographic order of (x', y').
            const bdd allowed = moves & env_here;
            auto each = [&](const std::vector<bool>& step) {
                append_number(successor(step));
                line += '\n';
            };
            if (!walk_assignments(allowed, next_all, next_all.size(), each) && !sorted_assignments(allowed, next_all, each))
                for_each_assignment(allowed, next_all, each);
            line += '\n';
            out.write(line.data(), static_cast<std::streamsize>(line.size()));
            continue;
        }
        bool first = true;
        // The inputs with a move, in order, each with its smallest output: by a walk over the
        // nodes when the variable order allows it, else by cofactors (the same choice).
        auto emit = [&](const std::vector<bool>& step) {
            out << (first ? "" : ", ") << successor(step);
            first = false;
        };
        const bool walked = walk_assignments(moves, next_all, static_cast<size_t>(g.n_in), emit);
        std::vector<bool> outv;
        if (!walked) for_each_cofactor(moves, next_in, [&](const std::vector<bool>& in, const bdd& answers) {
            if (!walker.smallest(answers, next_out, outv)) outv = smallest_assignment(answers, next_out);
            std::vector<bool> step(in);
            step.insert(step.end(), outv.begin(), outv.end());
            emit(step);
        });
        if (mode.json) out << "]\n}" << (table.empty() ? "" : ",") << "\n\n";
        else out << "\n";
    }
    if (mode.json) out << "}}\n";
    return table.size();
}

}  // namespace gk
