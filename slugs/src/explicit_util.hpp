// Helpers for explicit-state extraction that do not depend on the BDD variable order.
#pragma once

#include <bdd.h>

#include <functional>
#include <string>
#include <vector>

namespace gk {

/// The conjunction of literals var[k] = values[k].
bdd cube_of(const std::vector<int>& vars, const std::vector<bool>& values);

/// Calls `visit` for every assignment of `vars` (BDD variable numbers) under which `f` is
/// satisfiable, in lexicographic order of `vars` (vars[0] most significant, 0 before 1).
/// `f` may depend on other variables too (they are left free). Independent of the
/// variable order, so the output of extraction is deterministic under reordering.
void for_each_assignment(const bdd& f, const std::vector<int>& vars,
                         const std::function<void(const std::vector<bool>&)>& visit);

/// The lexicographically smallest assignment of `vars` (vars[0] most significant) under
/// which `f` is satisfiable; `f` must not be FALSE.
std::vector<bool> smallest_assignment(const bdd& f, const std::vector<int>& vars);

/// As for_each_assignment, and passes `visit` also the cofactor of `f` under the assignment
/// (never FALSE), which the enumeration has computed anyway.
void for_each_cofactor(const bdd& f, const std::vector<int>& vars,
                       const std::function<void(const std::vector<bool>&, const bdd&)>& visit);

/// Reads BDDs under a total assignment of some variables without BDD operations (it only
/// walks nodes, so nothing is allocated, referenced or collected). `set` assigns a variable;
/// the assignment of a variable stays until it is set again.
class NodeWalker {
public:
    NodeWalker();
    void set(int var, bool value) { value_[var] = value ? 1 : 0; }
    /// Whether `f` is TRUE under the assignment; false in `known` when `f` reads a variable
    /// that was never set (the caller then uses BDD operations instead).
    bool holds(const bdd& f, bool& known) const;
    /// The lexicographically smallest assignment of `vars` (vars[0] most significant) under
    /// which `f` (not FALSE, over `vars` only) is satisfiable, when `vars` are in increasing
    /// BDD level order: then it is the path that takes the else-branch whenever that is not
    /// FALSE. False when the precondition does not hold (the caller uses
    /// smallest_assignment).
    bool smallest(const bdd& f, const std::vector<int>& vars, std::vector<bool>& out) const;

private:
    std::vector<signed char> value_;  // per BDD variable: 0, 1, or -1 (never set)
};

/// Without BDD operations (a walk over the nodes of `f`): calls `visit` for every assignment
/// of vars[0..n_all) under which `f` is satisfiable, in lexicographic order (vars[0] most
/// significant), passing the whole of `vars`, with vars[n_all..) set to their
/// lexicographically smallest values for it. Requires `vars` in increasing BDD level order
/// and `f` over `vars` only; returns false, visiting nothing, when that does not hold (the
/// caller then uses for_each_assignment / smallest_assignment, which hold under any order).
bool walk_assignments(const bdd& f, const std::vector<int>& vars, size_t n_all,
                      const std::function<void(const std::vector<bool>&)>& visit);

/// Without BDD operations, under any variable order: calls `visit` for every assignment of
/// `vars` under which `f` is TRUE, in lexicographic order (vars[0] most significant), as
/// for_each_assignment does when `f` reads only `vars`. The assignments are collected from
/// f's paths to TRUE (disjoint; each with the variables it skips filled in every way), then
/// sorted. Returns false, visiting nothing, when `f` reads a variable outside `vars` or
/// `vars` has more than 64 entries (the caller then uses for_each_assignment).
bool sorted_assignments(const bdd& f, const std::vector<int>& vars,
                        const std::function<void(const std::vector<bool>&)>& visit);

/// `s` with JSON string escapes.
std::string json_escape(const std::string& s);

}  // namespace gk
