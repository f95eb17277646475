// Which combinations of SLUGS's options are allowed (see combinations.hpp).
#include "combinations.hpp"

namespace gk {

std::string combination_error(const Options& o) {
    // The analyses stand alone (SLUGS a188d83, main.cpp's list of permitted combinations);
    // only --analyzeInitialPositions takes a modifier, --restrictToReachableStates.
    const int analyses = o.analyze_initial + o.analyze_assumptions + o.weakened_safety + o.analyze_safety_liveness +
                         o.interesting_run + o.abstract_trace;
    const int outputs = o.explicit_strategy + o.permissive + o.symbolic_strategy + o.simple_symbolic + o.interactive +
                        o.counter_strategy;
    if (o.restrict_reachable && !o.analyze_initial) return "--restrictToReachableStates needs --analyzeInitialPositions";
    if (analyses > 0) {
        if (analyses > 1 || outputs > 0 || o.robotics || o.bias_for_action || o.simple_recovery || o.json)
            return "an analysis (--analyze..., --compute...) cannot be combined with other SLUGS options";
        if (!o.output.empty() && (o.analyze_assumptions || o.weakened_safety || o.analyze_safety_liveness))
            return "the assumption analyses write their report to standard output and take no OUTPUT file";
        return "";
    }
    if (o.json && !o.explicit_strategy) return "--jsonOutput needs --explicitStrategy";
    if (o.counter_strategy && (o.explicit_strategy || o.json))
        return "--counterStrategy cannot be combined with --explicitStrategy or --jsonOutput";
    if (outputs > 1) return "at most one of --explicitStrategy, --extractExplicitPermissiveStrategy, --symbolicStrategy, "
                            "--simpleSymbolicStrategy, --interactiveStrategy, --counterStrategy can be given";
    if (o.counter_strategy && (o.bias_for_action || o.simple_recovery))
        return "--counterStrategy cannot be combined with --biasForAction or --simpleRecovery";
    if (o.simple_recovery && !(o.explicit_strategy || o.symbolic_strategy || o.simple_symbolic))
        return "--simpleRecovery needs --explicitStrategy, --symbolicStrategy or --simpleSymbolicStrategy";
    if (o.interactive && o.robotics) return "--interactiveStrategy cannot be combined with --sysInitRoboticsSemantics";
    return "";
}

}  // namespace gk
