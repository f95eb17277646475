// Dispatch of SLUGS's extensions (see extensions.hpp).
#include "extensions.hpp"

#include <cstdio>

#include "explicit_variants.hpp"
#include "preferred.hpp"

namespace gk {

void adjust_solve_options(const Options& opts, SolveOptions& sopts) {
    // Strategies from the standard fixpoint read its layers; --biasForAction recomputes its
    // own sets from the winning region.
    const bool strategy = opts.explicit_strategy || opts.permissive || opts.symbolic_strategy || opts.simple_symbolic ||
                          opts.interactive;
    sopts.keep_layers = strategy && !opts.bias_for_action;
}

int run_extension(Game& g, Gr1Result& res, const Options& opts, std::ostringstream& text, bool& write) {
    const bool strategy = opts.explicit_strategy || opts.permissive;
    if (strategy) {
        if (!res.realizable) return 0;
        PreferredMoves pm = opts.bias_for_action ? bias_preferred(g, res.winning) : standard_preferred(g, res);
        res = Gr1Result();  // the layers are in pm now
        g.freeze_order();
        ExplicitMode mode;
        mode.json = opts.json;
        mode.recovery = opts.simple_recovery;
        mode.permissive = opts.permissive;
        write_explicit_from_preferred(g, pm, mode, text);
        write = true;
        return 0;
    }
    if (opts.bias_for_action && !opts.symbolic_strategy && !opts.simple_symbolic && !opts.interactive) return 0;  // verdict only
    std::fprintf(stderr, "slugs: error: this option is not implemented yet\n");
    return 1;
}

}  // namespace gk
