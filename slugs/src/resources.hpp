// Memory of the BDD package: the node-table bound (--max-memory), the phase of the run, and
// the one way a run ends when memory runs out (docs/slugs.md, "Memory limits and running out of
// memory").
#pragma once

#include <string>

namespace gk {

/// Ratio of BDD nodes to entries of each of BuDDy's operator caches (bdd_setcacheratio).
constexpr int kCacheRatio = 4;

/// Bytes of the BDD package per node of its table: the node itself (BuDDy 2.4's BddNode,
/// five 32-bit words) plus its share of the six operator caches (apply, ite, quantification,
/// appex, replace, misc), each node_count / kCacheRatio entries of 24 bytes.
constexpr double kBytesPerNode = 20.0 + 6.0 * 24.0 / kCacheRatio;

/// An upper bound on the memory of the BDD package, from `--max-memory MB` or the
/// environment variable GAITKEEPER_MAX_MEMORY (the flag wins). `mb == 0`: no bound.
struct MemoryLimit {
    long mb = 0;
    std::string source;  ///< "--max-memory" or "GAITKEEPER_MAX_MEMORY", for messages

    /// The largest node table that fits: floor(mb * 2^20 / kBytesPerNode); 0 without a bound.
    long max_nodes() const;
};

/// Parses a number of megabytes (a positive integer, at most 2^22). Returns 0 if `text`
/// is not one.
long parse_megabytes(const char* text);

/// Names what the run is doing, for the out-of-memory message (`phase` is copied).
void set_phase(const std::string& phase);
const std::string& current_phase();

/// Installs the handlers of BuDDy's errors (kept by the package across bdd_init) and
/// records the limit for the messages. Call before bdd_init and again right after it.
void install_bdd_error_handler(const MemoryLimit& limit);

/// Ends the run (exit status 1, never a signal) with
///   slugs: error: out of memory: N BDD nodes (M MB) at PHASE
///   slugs: note: the limit that hit: ...
///   slugs: hint: ...
/// `nodes` is the node table in use when memory ran out; `by_limit` says whether the
/// --max-memory bound (rather than the operating system) refused the next allocation.
[[noreturn]] void out_of_memory(long nodes, bool by_limit);

/// To be called from BuDDy's resize hook (before it reallocates): which growth is attempted.
void note_table_resize(int oldsize, int newsize);

/// To be called after each garbage collection: with a --max-memory bound, a full-size table
/// that a collection leaves less than a tenth free ends the run as out of memory (BuDDy
/// would otherwise collect again after every few allocations, for minutes, before failing).
void check_after_gc(long table_nodes, long free_nodes);

/// The node table currently allocated by BuDDy (0 before bdd_init).
long bdd_table_nodes();

/// The process's CPU time [s] (std::clock), for the --verbose timings.
double cpu_seconds();

}  // namespace gk
