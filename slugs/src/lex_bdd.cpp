// The weakening's own BDDs in SLUGS's variable order (see lex_bdd.hpp).
#include "lex_bdd.hpp"

#include <algorithm>
#include <cassert>

namespace gk {
namespace {

std::uint64_t hash_node(int var, int low, int high) {
    std::uint64_t h = static_cast<std::uint32_t>(var);
    h = h * 0x9E3779B97F4A7C15ULL + static_cast<std::uint32_t>(low);
    h = h * 0x9E3779B97F4A7C15ULL + static_cast<std::uint32_t>(high);
    return h ^ (h >> 29);
}

}  // namespace

LexBdd::LexBdd(int num_vars) : n_(num_vars) {
    nodes_.push_back({n_, kFalse, kFalse});
    nodes_.push_back({n_, kTrue, kTrue});
    rehash(1024);
    kept_ = nodes_.size();
}

void LexBdd::rehash(size_t capacity) {
    table_.assign(capacity, -1);
    for (size_t id = 2; id < nodes_.size(); ++id) insert(static_cast<int>(id));
}

void LexBdd::insert(int id) {
    const Node& nd = nodes_[static_cast<size_t>(id)];
    const size_t mask = table_.size() - 1;
    size_t slot = hash_node(nd.var, nd.low, nd.high) & mask;
    while (table_[slot] != -1) slot = (slot + 1) & mask;
    table_[slot] = id;
}

int LexBdd::make(int v, int low, int high) {
    if (low == high) return low;
    assert(v < var(low) && v < var(high));
    const size_t mask = table_.size() - 1;
    size_t slot = hash_node(v, low, high) & mask;
    for (int id; (id = table_[slot]) != -1; slot = (slot + 1) & mask) {
        const Node& nd = nodes_[static_cast<size_t>(id)];
        if (nd.var == v && nd.low == low && nd.high == high) return id;
    }
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({v, low, high});
    table_[slot] = id;
    if (2 * nodes_.size() > table_.size()) rehash(2 * table_.size());
    return id;
}

void LexBdd::prepare() {
    if (stamp_.size() < nodes_.size()) {
        stamp_.resize(nodes_.size(), 0);
        memo_.resize(nodes_.size(), 0);
    }
    if (++epoch_ == 0) {  // wrapped around: forget every stamp
        std::fill(stamp_.begin(), stamp_.end(), 0u);
        epoch_ = 1;
    }
}

int LexBdd::from_buddy(const bdd& f, const std::vector<int>& index) {
    converted_.clear();  // (a map: f has few nodes, BuDDy's table may have millions)
    converted_[0] = kFalse;
    converted_[1] = kTrue;
    return convert(f.id(), index);
}

int LexBdd::convert(int r, const std::vector<int>& index) {
    if (auto it = converted_.find(r); it != converted_.end()) return it->second;
    const int v = index[static_cast<size_t>(bdd_var(r))];
    assert(v >= 0);
    const int low = convert(bdd_low(r), index);
    const int high = convert(bdd_high(r), index);
    ite_memo_.clear();
    const int result = ite_var(v, high, low);
    converted_.emplace(r, result);
    return result;
}

int LexBdd::ite_var(int v, int high, int low) {
    // "if v then high else low", where high and low do not read v but may read variables on
    // either side of it (BuDDy's order is not this one).
    if (high == low) return high;
    const int top = std::min(var(high), var(low));
    if (v < top) return make(v, low, high);
    assert(top != v);
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(high)) << 32) |
                              static_cast<std::uint32_t>(low);
    if (auto it = ite_memo_.find(key); it != ite_memo_.end()) return it->second;
    const int h0 = var(high) == top ? this->low(high) : high, h1 = var(high) == top ? this->high(high) : high;
    const int l0 = var(low) == top ? this->low(low) : low, l1 = var(low) == top ? this->high(low) : low;
    const int r0 = ite_var(v, h0, l0);
    const int r1 = ite_var(v, h1, l1);
    const int result = make(top, r0, r1);
    ite_memo_.emplace(key, result);
    return result;
}

int LexBdd::set_on_cube(int f, const std::vector<signed char>& cube, int value) {
    fixed_.clear();
    for (int v = 0; v < n_; ++v)
        if (cube[static_cast<size_t>(v)] >= 0) fixed_.push_back(v);
    values_ = &cube;
    value_ = value;
    prepare();
    return set_on_cube_rec(f, 0);
}

int LexBdd::set_on_cube_rec(int f, size_t t) {
    // t: the first of the cube's fixed variables not yet decided on the way down; those before
    // it lie above f's level. So a node at or above fixed_[t] is only ever reached with this t,
    // and its result is remembered by the node alone. Every node the recursion is called on
    // is one of f's, so it has a stamp (new nodes are results only).
    if (f == value_) return f;
    if (t == fixed_.size()) return value_;  // inside the cube
    const int q = fixed_[t];
    const int b = (*values_)[static_cast<size_t>(q)];
    if (var(f) > q) {  // f does not read v_q: only its branch b changes
        const int inside = set_on_cube_rec(f, t + 1);
        return b ? make(q, f, inside) : make(q, inside, f);
    }
    if (stamp_[static_cast<size_t>(f)] == epoch_) return memo_[static_cast<size_t>(f)];
    const int v = var(f), lo = low(f), hi = high(f);
    int result;
    if (v == q)
        result = b ? make(q, lo, set_on_cube_rec(hi, t + 1)) : make(q, set_on_cube_rec(lo, t + 1), hi);
    else {  // v is free in the cube (it lies before the next fixed variable)
        const int r0 = set_on_cube_rec(lo, t);
        result = make(v, r0, set_on_cube_rec(hi, t));
    }
    stamp_[static_cast<size_t>(f)] = epoch_;
    memo_[static_cast<size_t>(f)] = result;
    return result;
}

bool LexBdd::satisfiable(int f, const std::vector<signed char>& assignment) {
    values_ = &assignment;
    last_assigned_ = -1;
    for (int v = n_ - 1; v >= 0; --v)
        if (assignment[static_cast<size_t>(v)] >= 0) {
            last_assigned_ = v;
            break;
        }
    prepare();
    return satisfiable_rec(f);
}

bool LexBdd::satisfiable_rec(int f) {
    if (f <= kTrue) return f == kTrue;
    const int v = var(f);
    // Every inner node has a path to TRUE (it is reduced), and below the last assigned
    // variable every path agrees with the assignment.
    if (v > last_assigned_) return true;
    if (stamp_[static_cast<size_t>(f)] == epoch_) return false;  // found not to reach TRUE
    const signed char x = (*values_)[static_cast<size_t>(v)];
    const bool found = x == 0   ? satisfiable_rec(low(f))
                       : x == 1 ? satisfiable_rec(high(f))
                                : satisfiable_rec(low(f)) || satisfiable_rec(high(f));
    if (!found) stamp_[static_cast<size_t>(f)] = epoch_;
    return found;
}

std::vector<signed char> LexBdd::smallest_falsifying(int f) {
    assert(f != kTrue);
    std::vector<signed char> point(static_cast<size_t>(n_), 0);
    while (f != kFalse) {
        if (low(f) != kTrue) {
            f = low(f);
        } else {
            point[static_cast<size_t>(var(f))] = 1;
            f = high(f);
        }
    }
    return point;
}

bool LexBdd::false_under_point(int f) {
    // Follows the point from f down to a terminal, remembering the answer for every node on
    // the way (all of them read only variables whose point value the widening never frees
    // while it may still ask about them: they lie below the level asked about).
    path_.clear();
    while (f > kTrue && stamp_[static_cast<size_t>(f)] != epoch_) {
        path_.push_back(f);
        f = (*values_)[static_cast<size_t>(var(f))] ? high(f) : low(f);
    }
    const int answer = f <= kTrue ? (f == kFalse) : memo_[static_cast<size_t>(f)];
    for (int g : path_) stamp_[static_cast<size_t>(g)] = epoch_, memo_[static_cast<size_t>(g)] = answer;
    return answer != 0;
}

std::vector<signed char> LexBdd::widen(int f, const std::vector<signed char>& point) {
    std::vector<signed char> cube = point;
    values_ = &point;
    prepare();
    if (seen_.size() < nodes_.size()) seen_.resize(nodes_.size(), 0);
    frontier_.clear();
    if (f != kFalse) frontier_.push_back(f);
    for (int i = 0; i < n_; ++i) {  // (an empty frontier frees every remaining variable)
        const int p = point[static_cast<size_t>(i)];
        bool freeable = true;
        for (int x : frontier_) {
            assert(x != kTrue);
            if (var(x) == i && !false_under_point(p ? low(x) : high(x))) {
                freeable = false;
                break;
            }
        }
        if (freeable) cube[static_cast<size_t>(i)] = -1;
        if (++seen_epoch_ == 0) {
            std::fill(seen_.begin(), seen_.end(), 0u);
            seen_epoch_ = 1;
        }
        next_.clear();
        for (int x : frontier_)
            if (var(x) != i) next_.push_back(x), seen_[static_cast<size_t>(x)] = seen_epoch_;
        auto add = [this](int g) {
            if (g == kFalse || seen_[static_cast<size_t>(g)] == seen_epoch_) return;
            seen_[static_cast<size_t>(g)] = seen_epoch_;
            next_.push_back(g);
        };
        for (int x : frontier_) {
            if (var(x) != i) continue;
            add(p ? high(x) : low(x));
            if (freeable) add(p ? low(x) : high(x));
        }
        frontier_.swap(next_);
    }
    return cube;
}

void LexBdd::collect_if_large(std::initializer_list<int*> roots) {
    if (nodes_.size() < std::max<size_t>(kCollectFloor, 4 * kept_)) return;
    prepare();  // stamp_ marks the nodes kept
    std::vector<int> stack;
    for (int* r : roots) stack.push_back(*r);
    while (!stack.empty()) {
        const int f = stack.back();
        stack.pop_back();
        if (f <= kTrue || stamp_[static_cast<size_t>(f)] == epoch_) continue;
        stamp_[static_cast<size_t>(f)] = epoch_;
        stack.push_back(low(f));
        stack.push_back(high(f));
    }
    // Children are older than their parents (make appends), so renumbering in order keeps
    // that, and each child is renumbered before its parents.
    std::vector<int>& renumber = memo_;  // (memo_ is scratch, as large as the table)
    renumber[kFalse] = kFalse;
    renumber[kTrue] = kTrue;
    size_t next = 2;
    for (size_t id = 2; id < nodes_.size(); ++id) {
        if (stamp_[id] != epoch_) continue;
        const Node nd = nodes_[id];
        nodes_[next] = {nd.var, renumber[static_cast<size_t>(nd.low)], renumber[static_cast<size_t>(nd.high)]};
        renumber[id] = static_cast<int>(next++);
    }
    nodes_.resize(next);
    for (int* r : roots) *r = renumber[static_cast<size_t>(*r)];
    rehash(table_.size());  // the same size: the table does not shrink, so it stays warm in the cache
    kept_ = nodes_.size();
}

}  // namespace gk
