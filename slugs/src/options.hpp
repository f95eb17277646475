// Command line of the synthesizer (SLUGS's spelling of flags, docs/slugs.md, *Usage*).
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
    // SLUGS's extensions implemented here (docs/slugs.md, "Coverage of SLUGS's options").
    bool simple_recovery = false;     ///< --simpleRecovery
    bool bias_for_action = false;     ///< --biasForAction
    bool permissive = false;          ///< --extractExplicitPermissiveStrategy
    bool symbolic_strategy = false;   ///< --symbolicStrategy
    bool simple_symbolic = false;     ///< --simpleSymbolicStrategy
    bool interactive = false;         ///< --interactiveStrategy
    bool analyze_initial = false;     ///< --analyzeInitialPositions
    bool restrict_reachable = false;  ///< --restrictToReachableStates
    bool analyze_assumptions = false; ///< --analyzeAssumptions
    bool weakened_safety = false;     ///< --computeWeakenedSafetyAssumptions
    bool analyze_safety_liveness = false;  ///< --analyzeSafetyLivenessInteraction
    bool interesting_run = false;     ///< --computeInterestingRunOfTheSystem
    bool abstract_trace = false;      ///< --computeAbstractWinningTrace
    /// Whether the run goes through extensions.cpp rather than the default paths.
    bool uses_extension() const {
        return simple_recovery || bias_for_action || permissive || symbolic_strategy || simple_symbolic ||
               interactive || analyze_initial || analyze_assumptions || weakened_safety ||
               analyze_safety_liveness || interesting_run || abstract_trace;
    }
    long max_memory_mb = 0;           ///< --max-memory MB or GAITKEEPER_MAX_MEMORY (ours); 0: no bound
    std::string max_memory_source;    ///< which of the two set it
    std::string input;
    std::string output;               ///< empty: standard output
};

/// Parses argv. Returns 0 and fills `opts` on success; prints a one-line error (or the
/// usage for --help, returning 2 so that the caller exits 0) and returns 1 otherwise.
int parse_options(int argc, char** argv, Options& opts);

}  // namespace gk
