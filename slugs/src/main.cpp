// slugs: a GR(1) synthesizer with SLUGS's command line and formats (docs/slugs.md).
#include <chrono>
#include <cstring>
#include <cstdio>
#include <iostream>

#include "core.hpp"
#include "counter.hpp"
#include "diagnostics.hpp"
#include "extensions.hpp"
#include "game.hpp"
#include "gr1.hpp"
#include "options.hpp"
#include "output.hpp"
#include "parser.hpp"
#include "resources.hpp"
#include "strategy.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_game(const gk::Options& opts, gk::Game& game, std::chrono::steady_clock::time_point t0);

int run(const gk::Options& opts) {
    auto t0 = std::chrono::steady_clock::now();
    gk::set_phase("reading the specification");
    gk::Spec spec = gk::read_slugsin(opts.input);
    gk::BddOptions bopts;
    bopts.reorder = !opts.no_reorder;
    bopts.verbose = opts.verbose;
    bopts.limit.mb = opts.max_memory_mb;
    bopts.limit.source = opts.max_memory_source;
    gk::Game game(spec, bopts);
    if (opts.verbose)
        std::fprintf(stderr, "[slugs] parsed and translated in %.3f s: rho_e in %zu clusters, rho_s %d nodes, %d bits\n",
                     seconds_since(t0), game.env_clusters(), bdd_nodecount(game.sys_trans), spec.num_bits());

    // Out of memory from here on is reported with the BDD table as it is now. main's handler
    // runs after unwinding has destroyed `game` and the table with it, and said "0 BDD nodes
    // ... did not fit before any BDD was built" (the permissive strategy of
    // fastslow_fastslow_ICRA under a ulimit).
    try {
        return run_game(opts, game, t0);
    } catch (const std::bad_alloc&) {
        gk::out_of_memory(gk::bdd_table_nodes(), false);
    }
    return 1;  // not reached: out_of_memory exits
}

/// The synthesis and the output of run() on the game built from the specification.
int run_game(const gk::Options& opts, gk::Game& game, std::chrono::steady_clock::time_point t0) {
    gk::SolveOptions sopts;
    sopts.robotics_semantics = opts.robotics;
    sopts.recycling = opts.recycling;
    sopts.keep_layers = opts.explicit_strategy;
    if (opts.uses_extension()) gk::adjust_solve_options(opts, sopts);
    // Without an extension only res.realizable and, for the explicit strategy, Z and the
    // layers at reachable states are read (the counterstrategy solves its own game).
    sopts.reachable_only = !opts.uses_extension();
    sopts.verbose = opts.verbose;
    // The analyses that solve their own games skip the main synthesis (their output does not
    // read it). res.realizable is then only known where ENV_INIT is unsatisfiable (every game
    // is realizable in both semantics), which keeps the note below; nothing else reads it.
    const bool own_games = opts.uses_extension() && gk::replaces_synthesis(opts);
    gk::Gr1Result res;
    if (own_games) {
        res.realizable = game.env_init == bddfalse;
    } else {
        res = gk::solve_gr1(game, sopts);
        if (opts.verbose)
            std::fprintf(stderr, "[slugs] solved in %.3f s (%d outer iterations)\n", seconds_since(t0), res.outer_iterations);
    }

    if (!opts.uses_extension() || gk::prints_verdict(opts))
        std::cerr << (res.realizable ? "RESULT: Specification is realizable.\n" : "RESULT: Specification is unrealizable.\n");
    const bool env_init_empty = game.env_init == bddfalse;
    if (res.realizable && env_init_empty)
        std::cerr << "slugs: note: ENV_INIT is unsatisfiable, so the specification is realizable with no initial state\n";

    // The output goes to OUTPUT (through a temporary file renamed at the end) or standard
    // output as it is written: memory does not grow with it (docs/slugs.md, "The output file").
    // A failed write stops the writer at once (badbit throws): a full disk does not wait for
    // the rest of a many-GB strategy.
    gk::OutputBuffer sink(opts.output);
    std::ostream text(&sink);
    text.exceptions(std::ios::badbit);
    bool write = false;
    try {
        if (opts.uses_extension()) {
            const int rc = gk::run_extension(game, res, opts, text, write);
            if (rc != 0) return rc;  // ~OutputBuffer removes a temporary file
        } else if (opts.explicit_strategy && res.realizable) {
            game.freeze_order();
            gk::set_phase("explicit strategy extraction");
            gk::write_explicit_strategy(game, res, opts.json, text);
            write = true;
        } else if (opts.counter_strategy && !res.realizable) {
            res = gk::Gr1Result();  // free the system's layers before the dual fixpoint
            gk::set_phase("the environment's fixpoint (counterstrategy)");
            gk::EnvSolution env = gk::solve_env(game);
            game.freeze_order();
            gk::set_phase("counterstrategy extraction");
            gk::write_counterstrategy(game, env, opts.robotics, text);
            write = true;
        }
    } catch (const std::ios_base::failure&) {
        if (!sink.error()) throw;  // not the output's
        write = true;              // reported below
    }
    if (!write) {
        sink.discard();  // nothing to write: an existing OUTPUT stays as it was
    } else if (sink.error() || !sink.commit()) {
        sink.discard();
        std::fprintf(stderr, "%s: error: cannot write the output file: %s\n",
                     opts.output.empty() ? "<stdout>" : opts.output.c_str(), std::strerror(sink.error()));
        return 1;
    }
    if (opts.verbose) std::fprintf(stderr, "[slugs] done in %.3f s\n", seconds_since(t0));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && !std::strcmp(argv[1], "--explain")) return gk::explain_main(argc, argv);  // core.hpp
    gk::Options opts;
    int rc = gk::parse_options(argc, argv, opts);
    if (rc == 2) return 0;
    if (rc != 0) return 1;
    try {
        return run(opts);
    } catch (const gk::SpecError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        gk::out_of_memory(gk::bdd_table_nodes(), false);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "slugs: internal error: %s\n", e.what());
        return 1;
    }
}
