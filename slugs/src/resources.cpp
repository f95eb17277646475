// Memory limits and the out-of-memory exit (see resources.hpp).
#include "resources.hpp"

#include "output.hpp"

#include <bdd.h>
#include <sys/resource.h>

#include <cstdio>
#include <ctime>
#include <cstdlib>

namespace gk {
namespace {

MemoryLimit g_limit;
std::string g_phase = "start-up";
long g_resize_from = 0, g_resize_to = 0;  // the node-table growth BuDDy is attempting

/// BuDDy's errors. Running out of nodes (the --max-memory bound) or of memory (a failed
/// malloc/realloc of the node table or a cache) ends the run with the out-of-memory
/// message; the package must not continue, since it would go on with a table it could not
/// grow (BuDDy then divides by a zero table size: SIGFPE). Any other error is an internal
/// one: one line, exit status 1.
void bdd_error_handler(int code) {
    if (code == BDD_NODENUM) out_of_memory(bdd_getallocnum(), g_limit.mb > 0);
    if (code == BDD_MEMORY) {
        // A failed growth leaves BuDDy's size field at the size it tried to reach.
        const long n = bdd_getallocnum();
        out_of_memory(n == g_resize_to && g_resize_from > 0 ? g_resize_from : n, false);
    }
    std::fprintf(stderr, "slugs: error: BDD package: %s (at %s)\n", bdd_errstring(code), g_phase.c_str());
    std::fflush(stderr);
    discard_partial_output();  // _Exit runs no destructor: no half-written OUTPUT.part-PID is left
    std::_Exit(1);
}

/// Writes "ulimit -v 200000 KB" style text for a finite resource limit into `buf` (no heap:
/// this runs when memory is exhausted); returns false when the limit is infinite.
bool rlimit_text(int resource, const char* flag, char* buf, size_t size) {
    struct rlimit rl;
    if (getrlimit(resource, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return false;
    std::snprintf(buf, size, "ulimit %s %llu KB", flag, static_cast<unsigned long long>(rl.rlim_cur / 1024));
    return true;
}

}  // namespace

long MemoryLimit::max_nodes() const {
    if (mb <= 0) return 0;
    return static_cast<long>(static_cast<double>(mb) * 1048576.0 / kBytesPerNode);
}

long parse_megabytes(const char* text) {
    if (text == nullptr || *text == '\0') return 0;
    long v = 0;
    for (const char* p = text; *p; ++p) {
        if (*p < '0' || *p > '9') return 0;
        v = v * 10 + (*p - '0');
        if (v > (1L << 22)) return 0;
    }
    return v;
}

void set_phase(const std::string& phase) { g_phase = phase; }
const std::string& current_phase() { return g_phase; }

void install_bdd_error_handler(const MemoryLimit& limit) {
    g_limit = limit;
    bdd_error_hook(bdd_error_handler);
}

void note_table_resize(int oldsize, int newsize) {
    g_resize_from = oldsize;
    g_resize_to = newsize;
}

void check_after_gc(long table_nodes, long free_nodes) {
    const long cap = g_limit.max_nodes();
    if (cap <= 0 || table_nodes < cap) return;
    if (free_nodes * 10 < table_nodes) out_of_memory(table_nodes, true);
}

long bdd_table_nodes() { return bdd_isrunning() ? bdd_getallocnum() : 0; }

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void out_of_memory(long nodes, bool by_limit) {
    const double mb = static_cast<double>(nodes) * kBytesPerNode / 1048576.0;
    std::fprintf(stderr, "slugs: error: out of memory: %ld BDD nodes (%.0f MB) at %s\n", nodes, mb, g_phase.c_str());
    if (by_limit) {
        std::fprintf(stderr, "slugs: note: the limit that hit: %s %ld MB (a node table of at most %ld nodes)\n",
                     g_limit.source.c_str(), g_limit.mb, g_limit.max_nodes());
        std::fprintf(stderr, "slugs: hint: raise %s (or leave it unset): this specification needs more than %ld MB of BDDs\n",
                     g_limit.source.c_str(), g_limit.mb);
    } else {
        char os[64];
        const bool limited = rlimit_text(RLIMIT_AS, "-v", os, sizeof os) || rlimit_text(RLIMIT_DATA, "-d", os, sizeof os);
        std::fprintf(stderr, "slugs: note: the limit that hit: the operating system refused more memory (%s)\n",
                     limited ? os : "no ulimit is set: the machine's memory is exhausted");
        // The refused allocation need not be a BDD's (an explicit strategy's states, say), so
        // the hint says what the BDDs held, not that they needed more.
        if (nodes > 0)
            std::fprintf(stderr, "slugs: hint: allow the process more memory (ulimit -v, a larger machine); the BDD node table held %.0f MB when it ran out\n", mb);
        else
            std::fprintf(stderr, "slugs: hint: allow the process more memory (ulimit -v, a larger machine); the specification did not fit before any BDD was built\n");
    }
    std::fflush(stderr);
    discard_partial_output();  // _Exit runs no destructor: no half-written OUTPUT.part-PID is left
    std::_Exit(1);
}

}  // namespace gk
