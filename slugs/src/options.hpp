// Command line of the synthesizer (contract C1: SLUGS's spelling of flags).
#pragma once

#include <string>

namespace gk {

struct Options {
    bool explicit_strategy = false;   ///< --explicitStrategy
    bool json = false;                ///< --jsonOutput
    bool counter_strategy = false;    ///< --counterStrategy
    bool recycling = true;            ///< always on; --fixedPointRecycling is accepted, --noRecycling (ours) turns it off
    bool robotics = false;            ///< --sysInitRoboticsSemantics
    bool no_reorder = false;          ///< --noReordering (ours: for measurements)
    bool verbose = false;             ///< --verbose (ours: BDD statistics on stderr)
    long max_memory_mb = 0;           ///< --max-memory MB or GAITKEEPER_MAX_MEMORY (ours); 0: no bound
    std::string max_memory_source;    ///< which of the two set it
    std::string input;
    std::string output;               ///< empty: standard output
};

/// Parses argv. Returns 0 and fills `opts` on success; prints a one-line error (or the
/// usage for --help, returning 2 so that the caller exits 0) and returns 1 otherwise.
int parse_options(int argc, char** argv, Options& opts);

}  // namespace gk
