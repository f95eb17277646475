// Command-line parsing (see options.hpp).
#include "options.hpp"

#include "combinations.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "resources.hpp"

namespace gk {
namespace {

/// SLUGS flags that do not serve this project (other input formats or other games):
/// refused by name, with the way to get them from a real SLUGS.
const char* const kRefused[] = {
    "--IROSfastslow", "--twoDimensionalCost", "--nonDeterministicMotion", "--analyzeInterleaving",
    "--computeCNFFormOfTheSpecification", "--computeIncompleteInformationEstimator", "--cooperativeGR1Strategy",
};

/// SLUGS analyses not implemented yet (docs/slugs.md, coverage table): refused by name.
const char* const kPending[] = {
    "--analyzeAssumptions", "--computeWeakenedSafetyAssumptions",
};

/// SLUGS flags implemented by extensions.cpp, and the option each one sets.
struct Flag { const char* name; bool Options::*field; };
const Flag kExtensionFlags[] = {
    {"--simpleRecovery", &Options::simple_recovery},
    {"--biasForAction", &Options::bias_for_action},
    {"--extractExplicitPermissiveStrategy", &Options::permissive},
    {"--symbolicStrategy", &Options::symbolic_strategy},
    {"--simpleSymbolicStrategy", &Options::simple_symbolic},
    {"--interactiveStrategy", &Options::interactive},
    {"--analyzeInitialPositions", &Options::analyze_initial},
    {"--restrictToReachableStates", &Options::restrict_reachable},
    {"--analyzeSafetyLivenessInteraction", &Options::analyze_safety_liveness},
    {"--computeInterestingRunOfTheSystem", &Options::interesting_run},
    {"--computeAbstractWinningTrace", &Options::abstract_trace},
};

void usage(FILE* out) {
    std::fputs(
        "usage: slugs [--explicitStrategy [--jsonOutput] [--simpleRecovery]] [--counterStrategy]\n"
        "             [--extractExplicitPermissiveStrategy] [--symbolicStrategy|--simpleSymbolicStrategy]\n"
        "             [--interactiveStrategy] [--biasForAction] [--fixedPointRecycling]\n"
        "             [--sysInitRoboticsSemantics] [--max-memory MB] INPUT.slugsin [OUTPUT]\n"
        "       slugs --analyzeInitialPositions [--restrictToReachableStates] | --analyzeAssumptions |\n"
        "             --computeWeakenedSafetyAssumptions | --analyzeSafetyLivenessInteraction |\n"
        "             --computeInterestingRunOfTheSystem | --computeAbstractWinningTrace  INPUT.slugsin\n"
        "Decides GR(1) realizability of INPUT (verdict on stderr); --explicitStrategy writes a\n"
        "strategy for a realizable spec, --counterStrategy an environment strategy for an\n"
        "unrealizable one, to OUTPUT or standard output. --max-memory MB (or the environment\n"
        "variable GAITKEEPER_MAX_MEMORY) bounds the BDD node table and caches; running out of\n"
        "memory ends with 'slugs: error: out of memory: ...' and exit status 1. See docs/slugs.md.\n",
        out);
}

}  // namespace

int parse_options(int argc, char** argv, Options& opts) {
    int positional = 0;
    for (int k = 1; k < argc; ++k) {
        const char* a = argv[k];
        if (a[0] == '-' && a[1] != '\0') {
            if (!std::strcmp(a, "--explicitStrategy")) opts.explicit_strategy = true;
            else if (!std::strcmp(a, "--jsonOutput")) opts.json = true;
            else if (!std::strcmp(a, "--counterStrategy")) opts.counter_strategy = true;
            else if (!std::strcmp(a, "--fixedPointRecycling")) opts.recycling = true;
            else if (!std::strcmp(a, "--sysInitRoboticsSemantics")) opts.robotics = true;
            else if (!std::strcmp(a, "--noReordering")) opts.no_reorder = true;
            else if (!std::strcmp(a, "--noRecycling")) opts.recycling = false;
            else if (!std::strcmp(a, "--verbose")) opts.verbose = true;
            else if (!std::strcmp(a, "--max-memory") || !std::strncmp(a, "--max-memory=", 13)) {
                const char* v = a[12] == '=' ? a + 13 : (k + 1 < argc ? argv[++k] : nullptr);
                opts.max_memory_mb = parse_megabytes(v);
                opts.max_memory_source = "--max-memory";
                if (opts.max_memory_mb <= 0) {
                    std::fprintf(stderr, "slugs: error: --max-memory needs a positive whole number of megabytes (1 to 4194304), got '%s'\n", v ? v : "");
                    return 1;
                }
            }
            else if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
                usage(stdout);
                return 2;
            } else {
                bool known = false;
                for (const Flag& f : kExtensionFlags)
                    if (!std::strcmp(a, f.name)) opts.*f.field = known = true;
                if (known) continue;
                for (const char* u : kPending) {
                    if (!std::strcmp(a, u)) {
                        std::fprintf(stderr, "slugs: error: option '%s' of SLUGS is not implemented by this synthesizer yet; "
                                             "use a real SLUGS for it: gaitkeeper synth --backend slugs --slugs PATH "
                                             "(see docs/slugs.md)\n", a);
                        return 1;
                    }
                }
                for (const char* u : kRefused) {
                    if (!std::strcmp(a, u)) {
                        std::fprintf(stderr, "slugs: error: option '%s' of SLUGS is not implemented by this synthesizer "
                                             "(it does not serve gaitkeeper); use a real SLUGS for it: "
                                             "gaitkeeper synth --backend slugs --slugs PATH (see docs/slugs.md)\n", a);
                        return 1;
                    }
                }
                std::fprintf(stderr, "slugs: error: unknown option '%s' (try --help)\n", a);
                return 1;
            }
        } else {
            if (positional == 0) opts.input = a;
            else if (positional == 1) opts.output = a;
            else {
                std::fprintf(stderr, "slugs: error: unexpected argument '%s' (at most an input and an output file)\n", a);
                return 1;
            }
            ++positional;
        }
    }
    if (opts.max_memory_mb == 0) {
        const char* env = std::getenv("GAITKEEPER_MAX_MEMORY");
        if (env != nullptr && *env != '\0') {
            opts.max_memory_mb = parse_megabytes(env);
            opts.max_memory_source = "GAITKEEPER_MAX_MEMORY";
            if (opts.max_memory_mb <= 0) {
                std::fprintf(stderr, "slugs: error: GAITKEEPER_MAX_MEMORY needs a positive whole number of megabytes (1 to 4194304), got '%s'\n", env);
                return 1;
            }
        }
    }
    if (opts.input.empty()) {
        std::fprintf(stderr, "slugs: error: no input file given\n");
        usage(stderr);
        return 1;
    }
    if ((opts.symbolic_strategy || opts.simple_symbolic) && opts.output.empty()) {
        std::fprintf(stderr, "slugs: error: %s needs an OUTPUT file name (the BDD is written there)\n",
                     opts.symbolic_strategy ? "--symbolicStrategy" : "--simpleSymbolicStrategy");
        return 1;
    }
    const std::string why = combination_error(opts);
    if (!why.empty()) {
        std::fprintf(stderr, "slugs: error: %s (SLUGS does not permit this combination of options)\n", why.c_str());
        return 1;
    }
    return 0;
}

}  // namespace gk
