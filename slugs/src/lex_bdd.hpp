// A small BDD package of its own for the weakening's CNF steps (weakened_safety.cpp, steps 2
// and 4; docs/slugs.md, "Session 13"): the variables v_0, v_1, ... of SLUGS's clause lists in
// that fixed order, which is the order in which those steps read them.
#pragma once

#include <bdd.h>

#include <cstdint>
#include <initializer_list>
#include <unordered_map>
#include <vector>

namespace gk {

/// Reduced ordered BDDs over the variables 0 .. n-1, with variable v at level v (no
/// reordering). A function is a node number: 0 is FALSE, 1 TRUE. Nodes are unique (one
/// table), so two functions are equal iff their numbers are. Nothing is referenced or
/// collected behind the caller's back: collect() keeps what the caller names and renumbers it.
///
/// Why not BuDDy's BDDs: the steps that use this read the variables in their own order, the
/// lexicographic order of SLUGS's clause lists, while BuDDy's order is the one sifting found for
/// the game. In that order the smallest falsifying assignment is one path and a widening one
/// walk over a frontier (below), and a clause or cube is put into a function in one
/// recursion, with no per-literal operation.
///
/// An assignment or a cube is a vector over the variables: 0 or 1, or -1 (free).
class LexBdd {
public:
    static constexpr int kFalse = 0;
    static constexpr int kTrue = 1;
    static constexpr size_t kCollectFloor = 1u << 12;

    explicit LexBdd(int num_vars);
    int num_vars() const { return n_; }
    /// f's top variable; num_vars() for the two terminals.
    int var(int f) const { return nodes_[static_cast<size_t>(f)].var; }
    int low(int f) const { return nodes_[static_cast<size_t>(f)].low; }
    int high(int f) const { return nodes_[static_cast<size_t>(f)].high; }
    /// The node "if v then high else low" (low and high over variables after v).
    int make(int v, int low, int high);

    /// BuDDy's f, whose BDD variable b is variable index[b] here (f reads no b with index -1).
    /// It reads BuDDy's nodes only (bdd_var, bdd_low, bdd_high): no BuDDy operation runs.
    int from_buddy(const bdd& f, const std::vector<int>& index);

    /// The function that is `value` (kFalse or kTrue) on the points of `cube` and f elsewhere:
    /// f | cube for kTrue, f & !cube (f & the clause that the cube falsifies) for kFalse.
    int set_on_cube(int f, const std::vector<signed char>& cube, int value);

    /// Whether f has a point (a path to TRUE) that agrees with the partial assignment.
    bool satisfiable(int f, const std::vector<signed char>& assignment);

    /// The lexicographically smallest assignment of all variables (v_0 most significant, 0
    /// before 1) under which f is FALSE; f must not be TRUE. One path: at each node the
    /// else-branch is taken unless it is TRUE (every other node reaches FALSE), and a variable
    /// the path skips is 0.
    std::vector<signed char> smallest_falsifying(int f);

    /// The cube grown from `point` (f is FALSE there) by freeing v_0, v_1, ... in turn, each
    /// when the cube with it freed still has no point where f is TRUE; the freed variables are
    /// -1 in the result, the others keep point's values. One pass over the levels: the
    /// frontier is the set of f's nodes at or below level i that the cube reaches through
    /// levels 0 .. i-1; those below level i do not read v_i and are FALSE under point's values
    /// there (the cube before the question has no TRUE point), so freeing v_i adds a TRUE point
    /// iff some frontier node at level i has a child, the one off point's value, that is not
    /// FALSE under point's values on the levels below (one path each, remembered per node).
    std::vector<signed char> widen(int f, const std::vector<signed char>& point);

    /// Keeps only the nodes the functions *roots use, renumbering them (the roots are updated),
    /// when the table has grown past four times what the last collection kept, and past
    /// kCollectFloor nodes. Small collections keep the table in the processor's caches.
    void collect_if_large(std::initializer_list<int*> roots);
    size_t node_count() const { return nodes_.size(); }

private:
    struct Node {
        int var, low, high;
    };
    int set_on_cube_rec(int f, size_t t);
    bool satisfiable_rec(int f);
    int ite_var(int v, int high, int low);
    int convert(int r, const std::vector<int>& index);
    bool false_under_point(int f);
    void insert(int id);
    void rehash(size_t capacity);
    void prepare();  // scratch sized to the table, a new epoch_

    int n_;
    std::vector<Node> nodes_;
    std::vector<int> table_;  // open addressing over node numbers, -1 empty; size a power of 2
    size_t kept_ = 0;         // nodes kept by the last collection
    // Scratch of the operations, per node: a stamp and a value, valid while the stamp is epoch_.
    std::vector<unsigned> stamp_;
    std::vector<int> memo_;
    unsigned epoch_ = 0;
    // The operation in progress: set_on_cube's fixed variables, their values and its value; the
    // assignment satisfiable() follows and its last assigned variable; widen's point.
    std::vector<int> fixed_;
    const std::vector<signed char>* values_ = nullptr;
    int value_ = 0;
    int last_assigned_ = -1;
    // widen's frontier, the next one and their marks (a second stamp); false_under_point's path.
    std::vector<int> frontier_, next_, path_;
    std::vector<unsigned> seen_;
    unsigned seen_epoch_ = 0;
    // from_buddy: BuDDy node -> node here (-1 not yet), and the memo of one ite_var.
    std::unordered_map<int, int> converted_;
    std::unordered_map<std::uint64_t, int> ite_memo_;
};

}  // namespace gk
