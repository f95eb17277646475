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

/// `s` with JSON string escapes.
std::string json_escape(const std::string& s);

}  // namespace gk
