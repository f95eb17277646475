// The initial variable order (see order.hpp).
#include "order.hpp"

#include <cctype>
#include <cstdlib>
#include <iterator>
#include <map>
#include <string>

namespace gk {
namespace {

/// A bit's name read as bit `index` of integer variable `base` (index -1: not such a name),
/// with the range of the variable when the name gives one (SLUGS writes it on bit 0 only).
struct IntegerBit {
    std::string base;
    int index = -1;
    bool has_range = false;
    long lo = 0, hi = 0;
};

IntegerBit read_name(const std::string& name) {
    IntegerBit r;
    const size_t at = name.find('@');
    if (at != std::string::npos) {
        // name@k, or name@0.lo.hi on the least significant bit.
        const std::string tail = name.substr(at + 1);
        const size_t dot = tail.find('.');
        const std::string index = tail.substr(0, dot);
        if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) return r;
        r.base = name.substr(0, at);
        r.index = std::atoi(index.c_str());
        if (dot != std::string::npos) {
            const std::string range = tail.substr(dot + 1);
            const size_t dot2 = range.find('.');
            if (dot2 == std::string::npos) return IntegerBit{};
            r.has_range = true;
            r.lo = std::atol(range.substr(0, dot2).c_str());
            r.hi = std::atol(range.substr(dot2 + 1).c_str());
        }
        return r;
    }
    size_t end = name.size();
    while (end > 0 && std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
    if (end == name.size() || end == 0) return r;
    r.base = name.substr(0, end);
    r.index = std::atoi(name.c_str() + end);
    return r;
}

}  // namespace

std::vector<int> initial_bit_order(const Spec& s) {
    const int nbits = s.num_bits();
    // Integer variables: maximal runs of bits base@0, base@1, ... in the numbering.
    struct Variable {
        int first = 0, width = 1;
        bool full_range = true;
        bool added = false;  // some XOR joins one of its bits with a compound formula
    };
    std::vector<Variable> vars;
    std::vector<int> var_of(nbits);
    for (int b = 0; b < nbits;) {
        const IntegerBit head = read_name(s.bit_name(b));
        Variable v;
        v.first = b;
        if (head.index == 0) {
            while (b + v.width < nbits) {
                const IntegerBit next = read_name(s.bit_name(b + v.width));
                if (next.base != head.base || next.index != v.width || next.has_range) break;
                ++v.width;
            }
            v.full_range = !head.has_range || (head.lo == 0 && v.width < 62 && head.hi == (1L << v.width) - 1);
        }
        for (int k = 0; k < v.width; ++k) var_of[b + k] = static_cast<int>(vars.size());
        vars.push_back(v);
        b += v.width;
    }
    // The bit a formula node is, through negations (-1: a compound formula or a constant).
    auto literal_bit = [&](int n) {
        while (s.nodes[n].op == FormulaNode::NOT) n = s.nodes[n].a;
        return s.nodes[n].op == FormulaNode::VAR ? s.nodes[n].a : -1;
    };
    for (const FormulaNode& n : s.nodes) {
        if (n.op != FormulaNode::XOR) continue;
        const int x = literal_bit(n.a), y = literal_bit(n.b);
        if ((x >= 0) != (y >= 0)) vars[var_of[x >= 0 ? x : y]].added = true;
    }
    // Coordinates by width, in the order of their first bits; a class needs two of them (a lone
    // coordinate, such as the fine spec's orientation, keeps its place).
    std::map<int, std::vector<int>> class_of_width;
    for (size_t k = 0; k < vars.size(); ++k)
        if (vars[k].width >= 2 && vars[k].full_range && vars[k].added) class_of_width[vars[k].width].push_back(static_cast<int>(k));
    for (auto it = class_of_width.begin(); it != class_of_width.end();) it = it->second.size() < 2 ? class_of_width.erase(it) : std::next(it);
    std::vector<int> order;
    order.reserve(nbits);
    for (size_t k = 0; k < vars.size(); ++k) {
        const Variable& v = vars[k];
        auto cls = class_of_width.find(v.width);
        const bool coordinate = cls != class_of_width.end() && v.width >= 2 && v.full_range && v.added;
        if (!coordinate) {
            for (int i = 0; i < v.width; ++i) order.push_back(v.first + i);
        } else if (cls->second.front() == static_cast<int>(k)) {
            for (int i = v.width - 1; i >= 0; --i)
                for (int member : cls->second) order.push_back(vars[member].first + i);
        }  // else: placed with the first variable of its class
    }
    return order;
}

}  // namespace gk
