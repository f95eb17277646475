// The integer variables of SLUGS's structured compiler, as the analyses' tables show them:
// bits `x@0.min.max` (the lowest), `x@1`, `x@2`, ... form one integer x.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "spec.hpp"

namespace gk {

/// One integer: its lowest bit, the higher bits in order, and its least value.
struct IntegerGroup {
    int master = -1;
    std::vector<int> higher;
    unsigned long min_value = 0;
};

/// The columns of the tables: which bits belong to an integer, and the integers.
struct IntegerGroups {
    std::vector<bool> grouped;                   ///< per bit: its name has an '@' (no plain column)
    std::map<std::string, IntegerGroup> groups;  ///< by the name before the '@'
    std::map<int, std::string> master_of;        ///< lowest bit -> integer name
};

/// Reads the groups from the bit names of `spec` as SLUGS does: every name with an '@' is
/// grouped (a trailing '@' gives no column at all); `x@0.` starts x and gives its range;
/// `x@k` must be x's k-th higher bit. Throws SpecError for names that break the pattern.
IntegerGroups integer_groups(const Spec& spec);

}  // namespace gk
