// Integer variables of the structured compiler (see integer_groups.hpp).
#include "integer_groups.hpp"

#include "diagnostics.hpp"

namespace gk {

namespace {

/// Reads an unsigned decimal number at s[pos...]; false when there is none.
bool read_number(const std::string& s, size_t& pos, unsigned long& value) {
    const size_t start = pos;
    value = 0;
    while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') value = 10 * value + (s[pos++] - '0');
    return pos > start;
}

}  // namespace

IntegerGroups integer_groups(const Spec& spec) {
    IntegerGroups c;
    const int n = spec.num_bits();
    c.grouped.assign(n, false);
    for (int b = 0; b < n; ++b) {
        const std::string& name = spec.bit_name(b);
        const size_t at = name.find('@');
        if (at == std::string::npos) continue;
        c.grouped[b] = true;
        if (at + 1 >= name.size()) continue;
        const std::string key = name.substr(0, at);
        IntegerGroup& gr = c.groups[key];
        if (at + 2 < name.size() && name[at + 1] == '0' && name[at + 2] == '.') {
            if (!gr.higher.empty())
                throw SpecError("slugs: error: bit '" + name + "' of an integer variable comes after its higher bits");
            size_t pos = at + 3;
            unsigned long max_value = 0;
            if (!read_number(name, pos, gr.min_value) || pos >= name.size() || !read_number(name, ++pos, max_value))
                throw SpecError("slugs: error: cannot read the range of the integer variable bit '" + name +
                                "' (expected name@0.min.max)");
            gr.master = b;
            c.master_of[b] = key;
        } else {
            size_t pos = at + 1;
            unsigned long k = 0;
            gr.higher.push_back(b);
            if (!read_number(name, pos, k))
                throw SpecError("slugs: error: cannot read the bit number of the integer variable bit '" + name + "'");
            if (k != gr.higher.size())
                throw SpecError("slugs: error: the bits of an integer variable are out of order at '" + name + "'");
        }
    }
    return c;
}

}  // namespace gk
