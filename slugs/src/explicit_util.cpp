// Order-independent enumeration of assignments (see explicit_util.hpp).
#include "explicit_util.hpp"

#include <cstdio>

namespace gk {

bdd cube_of(const std::vector<int>& vars, const std::vector<bool>& values) {
    bdd c = bddtrue;
    for (size_t k = vars.size(); k-- > 0;) c &= values[k] ? bdd_ithvar(vars[k]) : bdd_nithvar(vars[k]);
    return c;
}

namespace {

void enumerate(const bdd& f, const std::vector<int>& vars, size_t depth, std::vector<bool>& cur,
               const std::function<void(const std::vector<bool>&)>& visit) {
    if (f == bddfalse) return;
    if (depth == vars.size()) {
        visit(cur);
        return;
    }
    for (int v = 0; v < 2; ++v) {
        cur[depth] = v != 0;
        bdd sub = bdd_restrict(f, v ? bdd_ithvar(vars[depth]) : bdd_nithvar(vars[depth]));
        enumerate(sub, vars, depth + 1, cur, visit);
    }
}

}  // namespace

void for_each_assignment(const bdd& f, const std::vector<int>& vars,
                         const std::function<void(const std::vector<bool>&)>& visit) {
    std::vector<bool> cur(vars.size(), false);
    enumerate(f, vars, 0, cur, visit);
}

std::vector<bool> smallest_assignment(const bdd& f, const std::vector<int>& vars) {
    std::vector<bool> out(vars.size(), false);
    bdd g = f;
    for (size_t k = 0; k < vars.size(); ++k) {
        bdd zero = bdd_restrict(g, bdd_nithvar(vars[k]));
        if (zero != bddfalse) {
            g = zero;
        } else {
            out[k] = true;
            g = bdd_restrict(g, bdd_ithvar(vars[k]));
        }
    }
    return out;
}

std::string json_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return out;
}

}  // namespace gk
