// Dispatch of SLUGS's extensions (see extensions.hpp).
#include "extensions.hpp"

#include <cstdio>

#include <iostream>

#include "abstract_trace.hpp"
#include "analyze_assumptions.hpp"
#include "explicit_variants.hpp"
#include "initial_positions.hpp"
#include "interesting_run.hpp"
#include "interactive.hpp"
#include "preferred.hpp"
#include "resources.hpp"
#include "safety_liveness.hpp"
#include "symbolic.hpp"
#include "weakened_safety.hpp"

namespace gk {

void adjust_solve_options(const Options& opts, SolveOptions& sopts) {
    // Strategies from the standard fixpoint read its layers; --biasForAction recomputes its
    // own sets from the winning region.
    const bool strategy = opts.explicit_strategy || opts.permissive || opts.symbolic_strategy || opts.simple_symbolic ||
                          opts.interactive;
    sopts.keep_layers = (strategy && !opts.bias_for_action) || opts.interesting_run;
    // The analyses and the shell read the complete winning region, realizable or not.
    if (!strategy || opts.interactive) sopts.early_exit = false;
}

bool prints_verdict(const Options& opts) {
    return !(opts.analyze_initial || opts.analyze_assumptions || opts.weakened_safety || opts.analyze_safety_liveness ||
             opts.interesting_run || opts.abstract_trace);
}

bool replaces_synthesis(const Options& opts) {
    return opts.analyze_assumptions || opts.weakened_safety || opts.analyze_safety_liveness || opts.abstract_trace;
}

int run_extension(Game& g, Gr1Result& res, const Options& opts, std::ostream& text, bool& write) {
    const bool strategy = opts.explicit_strategy || opts.permissive;
    if (strategy) {
        if (!res.realizable) return 0;
        PreferredMoves pm = opts.bias_for_action ? bias_preferred(g, res.winning) : standard_preferred(g, res);
        res = Gr1Result();  // the layers are in pm now
        g.freeze_order();
        set_phase(opts.permissive ? "permissive strategy extraction"
                                  : opts.simple_recovery ? "explicit strategy extraction (with recovery)"
                                                         : "explicit strategy extraction");
        ExplicitMode mode;
        mode.json = opts.json;
        mode.recovery = opts.simple_recovery;
        mode.permissive = opts.permissive;
        write_explicit_from_preferred(g, pm, mode, text);
        write = true;
        return 0;
    }
    if (opts.symbolic_strategy || opts.simple_symbolic) {
        if (!res.realizable) return 0;
        set_phase("symbolic strategy extraction");
        PreferredMoves pm = opts.bias_for_action ? bias_preferred(g, res.winning) : standard_preferred(g, res);
        res = Gr1Result();
        g.freeze_order();
        // --simpleRecovery changes only the initial states, which the dump does not contain.
        write = true;  // a failed write throws (main.cpp reports it and removes the temporary file)
        write_symbolic_strategy(g, pm, opts.simple_symbolic, text);
        return 0;
    }
    if (opts.interactive) {
        set_phase("the interactive strategy");
        if (!res.realizable) {
            res = Gr1Result();  // the environment's counterstrategy shell solves its own fixpoint
            return run_counter_interactive(g, std::cin, std::cout);
        }
        PreferredMoves pm = opts.bias_for_action ? bias_preferred(g, res.winning) : standard_preferred(g, res);
        res = Gr1Result();
        g.freeze_order();
        return run_interactive(g, pm, std::cin, std::cout);
    }
    if (opts.analyze_initial) {
        set_phase("the analysis of the initial positions");
        g.freeze_order();
        analyze_initial_positions(g, res.winning, opts.restrict_reachable, text);
        write = true;
        return 0;
    }
    // The assumption analyses keep reordering on: they sift at their own solves' checkpoints
    // (their results never depend on the order).
    if (opts.analyze_assumptions) {
        set_phase("the analysis of the assumptions");
        analyze_assumptions(g, text);
        write = true;
        return 0;
    }
    if (opts.weakened_safety) {
        set_phase("the weakened safety assumptions");
        compute_weakened_safety(g, text, opts.verbose);
        write = true;
        return 0;
    }
    if (opts.analyze_safety_liveness) {
        set_phase("the analysis of safety and liveness");
        analyze_safety_liveness(g, text);
        write = true;
        return 0;
    }
    if (opts.interesting_run) {
        set_phase("the interesting run");
        PreferredMoves pm = standard_preferred(g, res);
        res = Gr1Result();
        g.freeze_order();
        write_interesting_run(g, pm, text);
        write = true;
        return 0;
    }
    if (opts.abstract_trace) {
        set_phase("the abstract winning trace");
        g.freeze_order();
        write_abstract_traces(g, text);
        write = true;
        return 0;
    }
    if (opts.bias_for_action && !opts.symbolic_strategy && !opts.simple_symbolic && !opts.interactive) return 0;  // verdict only
    std::fprintf(stderr, "slugs: error: this option is not implemented yet\n");
    return 1;
}

}  // namespace gk
