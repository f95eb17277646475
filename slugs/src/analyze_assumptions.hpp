// --analyzeAssumptions: which assumptions a realizable specification needs, and which ones
// shorten the system's way to its goals (SLUGS's analysis of that name; docs/slugs.md,
// "The assumption analyses").
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "game.hpp"

namespace gk {

/// How SLUGS names an assumption in the report: the "## name" comment before its line, or
/// "Safety Assumption k" / "Liveness Assumption k" (k counts from 1 within the section);
/// "Automatically added TRUE liveness assumption" when ENV_LIVENESS is empty.
std::vector<std::string> safety_assumption_names(const Spec& spec);
std::vector<std::string> liveness_assumption_names(const Spec& spec);

/// Writes SLUGS's report for `g` to `out`. With W the winning positions and D_j[k] the
/// k-th iterate of mu Y of goal j in the last iteration of nu Z (ReactiveDistances), for
/// the spec and for the spec without one assumption:
///  - unrealizable (standard semantics): one line saying so, nothing else;
///  - each ENV_TRANS line, dropped (rho_e := the other lines), is "crucially needed" if the
///    rest is unrealizable; else it "makes more positions winning" if W shrinks (which helps
///    the robotics semantics if W & theta_e shrinks); else it "is redundant" if rho_e does
///    not change; else it "makes reaching the system goals j, ... easier" for each j whose
///    D_j differs in some iterate k (D_j of the spec read at min(k, last)), marked "(but
///    not in most general stategy)" [sic] when no differing position is reachable in the
///    most general strategy; else it "is superfluous";
///  - each ENV_LIVENESS goal, dropped, the same without the redundancy test -- and, as in
///    SLUGS a188d83, with rho_e := TRUE for all of them.
/// The most general strategy of goal j takes, from each position and next input, the
/// transitions of the first mu Y round that has any for them (union over the environment goals of
/// rho_s & (live | (!J^e_i & X_i'))); its reachable positions are the least fixpoint from
/// theta_e & theta_s under all goals' strategies, switching goal j after a J^s_j step.
void analyze_assumptions(Game& g, std::ostream& out);

}  // namespace gk
