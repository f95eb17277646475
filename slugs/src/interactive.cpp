// --interactiveStrategy: a command shell over the strategy (see interactive.hpp).
#include "interactive.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <string>

#include "counter.hpp"
#include "explicit_util.hpp"
#include "seeded_random.hpp"
#include "symbolic.hpp"

namespace gk {

namespace {

/// The environment's positional strategies for an unrealizable game, one for each liveness
/// assumption i, over (x, y, x'): the moves memorised by the dual fixpoint (counter.hpp),
/// taken in the order they were found (Z layer l, then system goal j, then the X iterate k
/// of the last nu Y iteration, the layer that finds the fixpoint included). Move k is
///   M = rho_e & forall y'. (rho_s -> (!J^s_j | Z_l') & Y_lj' & (J^e_i | X_k')),
/// and each state takes every move of the first M that has one there.
std::vector<bdd> env_positional_strategies(Game& g, const EnvSolution& env) {
    const bdd rho_e = g.env_trans();
    std::vector<bdd> strategies;
    for (size_t i = 0; i < g.env_goals.size(); ++i) {
        bdd covered = bddfalse, strategy = bddfalse;
        for (size_t l = 0; l < env.x.size(); ++l)
            for (size_t j = 0; j < g.sys_goals.size(); ++j) {
                const bdd live = ((!g.sys_goals[j]) | g.prime(env.z[l])) & g.prime(env.y[l][j]);
                for (const bdd& x : env.x[l][j][i]) {
                    const bdd moves =
                        rho_e & bdd_appall(g.sys_trans, live & (g.env_goals[i] | g.prime(x)), bddop_imp, g.cube_next_out);
                    const bdd fresh = bdd_exist(moves, g.cube_next) & !covered;
                    strategy |= fresh & moves;
                    covered |= fresh;
                    g.checkpoint();
                }
            }
        strategies.push_back(strategy);
    }
    return strategies;
}

class Shell {
public:
    /// `winning`: the region of the player who wins (the system's when `realizable`, else the
    /// environment's); `strategies`: that player's positional strategies, one per liveness
    /// guarantee (realizable) or assumption (not).
    Shell(const Game& g, bool realizable, const bdd& winning, std::vector<bdd> strategies, std::istream& in,
          std::ostream& out)
        : g_(g), realizable_(realizable), winning_(winning), in_(in), out_(out), strategies_(std::move(strategies)) {
        for (int b = 0; b < g.spec.num_bits(); ++b) cur_.push_back(cur_var(b));
        for (int b = 0; b < g.spec.num_bits(); ++b) next_.push_back(next_var(b));
        declared_ = g.spec.declaration_order;
        if (static_cast<int>(declared_.size()) != g.spec.num_bits()) {
            declared_.clear();
            for (int b = 0; b < g.spec.num_bits(); ++b) declared_.push_back(b);
        }
        for (int b : declared_) declared_cur_.push_back(cur_var(b)), declared_next_.push_back(next_var(b));
        for (int b = g.n_in; b < g.spec.num_bits(); ++b) next_out_.push_back(next_var(b));
    }

    /// Returns 0 at QUIT, EXIT or the end of the input; 1 after XMAKETRANS on an
    /// unrealizable game (SLUGS stops there with an error).
    int run() {
        for (;;) {
            out_ << "> " << std::flush;
            std::string command;
            while (command.empty()) {
                if (!std::getline(in_, command)) return 0;
                command = trim(command);
            }
            std::transform(command.begin(), command.end(), command.begin(), [](unsigned char c) { return std::toupper(c); });
            if (command == "QUIT" || command == "EXIT") return 0;
            if (command == "STARTPOS") startpos();
            else if (command == "SETPOS") position_ = read_bits("Position: \n", false, true, true);
            else if (command == "CHECKTRANS") checktrans();
            else if (command == "MOVE") move();
            else if (command == "XMAKETRANS") {
                if (!realizable_) {
                    out_ << "\n" << std::flush;
                    std::cerr << "Error: XMAKETRANS is only supported for realizable specifications" << std::endl;
                    return 1;
                }
                xmaketrans(false);
            }
            else if (command == "XMAKETRANSRANDOM") xmaketrans(true);
            else if (command == "XPRINTINPUTS") xprint(true);
            else if (command == "XPRINTOUTPUTS") xprint(false);
            else if (command == "XGETNOFLIVENESSPROPERTIES")
                out_ << "\n" << g_.env_goals.size() << "\n" << g_.sys_goals.size() << std::endl;
            else if (command == "XGETINIT") xgetinit();
            else if (command == "XCOMPLETEINIT") xcompleteinit();
            else if (command == "XSTRATEGYTRANSITION") xstrategytransition();
            else out_ << "Error: Did not understand command '" << command << "'" << std::endl;
        }
    }

private:
    const Game& g_;
    const bool realizable_;
    const bdd winning_;
    std::istream& in_;
    std::ostream& out_;
    std::vector<bdd> strategies_;
    std::vector<int> cur_, next_, next_out_;
    // SLUGS's variable order (the file's; an output may come before an input): the order in
    // which it asks for and lists whole positions, takes the smallest one and draws coins.
    std::vector<int> declared_, declared_cur_, declared_next_;
    bdd position_ = bddfalse;  // over the unprimed bits
    size_t goal_ = 0;          // for XMAKETRANS
    bdd safe_next_ = bddfalse; // XSTRATEGYTRANSITION's look-ahead, computed on first use
    GlibcRandom rng_;          // XMAKETRANSRANDOM's coins: glibc's rand() never seeded, as SLUGS's

    static std::string trim(const std::string& s) {
        const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
        return a == std::string::npos ? "" : s.substr(a, b - a + 1);
    }

    bool value_of(const bdd& f, int var) const { return (f & bdd_ithvar(var)) != bddfalse; }

    /// Asks for the bits of the given kinds (` - name: `) and returns their cube.
    bdd read_bits(const char* title, bool primed, bool inputs, bool outputs) {
        out_ << title;
        bdd cube = bddtrue;
        for (int b : declared_) {
            if (g_.spec.is_input(b) ? !inputs : !outputs) continue;
            out_ << " - " << g_.spec.bit_name(b) << (primed ? "'" : "") << ": " << std::flush;
            int value = 0;
            if (!(in_ >> value)) {
                out_ << "    -> Error reading value. Assuming 0.\n";
                in_.clear();
                std::string skip;
                in_ >> skip;
                value = 0;
            } else if (value != 0 && value != 1) {
                out_ << "    -> Value != 0 or 1. Assuming 1.\n";
                value = 1;
            }
            const int var = primed ? next_var(b) : cur_var(b);
            cube &= value ? bdd_ithvar(var) : bdd_nithvar(var);
        }
        return cube;
    }

    void startpos() {
        const bdd init = winning_ & g_.env_init & g_.sys_init;
        if (init == bddfalse) {
            out_ << "Error: there is no winning initial position.\n";
            return;
        }
        position_ = cube_of(declared_cur_, smallest_assignment(init, declared_cur_));
        for (int b : declared_)
            out_ << " - " << g_.spec.bit_name(b) << ": " << (value_of(position_, cur_var(b)) ? 1 : 0) << "\n";
    }

    /// The three goal lists of CHECKTRANS and MOVE. The last one numbers the strategies by
    /// liveness guarantee, as SLUGS does also when they are the environment's (one per
    /// assumption); where there are fewer assumptions than guarantees SLUGS reads past its
    /// list, and we stop at its end.
    void goal_lists(const bdd& trans) {
        auto list = [&](const char* what, const std::vector<bdd>& sets, size_t count) {
            out_ << "- The transition is " << what;
            bool any = false;
            for (size_t k = 0; k < count && k < sets.size(); ++k)
                if ((sets[k] & trans) != bddfalse) out_ << (any ? ", " : "") << k, any = true;
            if (!any) out_ << "none";
            out_ << std::endl;
        };
        list("a goal transition for the following liveness assumptions: ", g_.env_goals, g_.env_goals.size());
        list("a goal transition for the following liveness guarantees: ", g_.sys_goals, g_.sys_goals.size());
        list("a possible transition in a strategy for the following goals: ", strategies_, g_.sys_goals.size());
    }

    void checktrans() {
        const bdd from = read_bits("From: \n", false, true, true);
        const bdd to = read_bits("To: \n", true, true, true);
        out_ << "Result: \n";
        out_ << ((from & winning_) == bddfalse ? "- The pre-position is not winning.\n" : "- The pre-position is winning.\n");
        out_ << ((from & to & g_.env_trans_at(from)) == bddfalse ? "- The transition VIOLATES the SAFETY ASSUMPTIONS\n"
                                                        : "- The transition SATISFIES the SAFETY ASSUMPTIONS\n");
        out_ << ((from & to & g_.sys_trans) == bddfalse ? "- The transition VIOLATES the SAFETY GUARANTEES\n"
                                                        : "- The transition SATISFIES the SAFETY GUARANTEES\n");
        goal_lists(from & to);
    }

    void move() {
        if (position_ == bddfalse) {
            out_ << "Error: The current position is undefined. Use SETPOS prior to calling MOVE." << std::endl;
            return;
        }
        out_ << "Guarantee No.: " << std::flush;
        size_t goal = 0;
        if (!(in_ >> goal)) {
            in_.clear();
            out_ << "    -> Error reading value. Aborting \n";
            return;
        }
        if (goal >= g_.sys_goals.size()) {
            out_ << "    -> Number too large. Aborting \n";
            return;
        }
        if (goal >= strategies_.size()) {
            // (An environment strategy numbered past the assumptions: SLUGS reads past its list.)
            out_ << "    -> Error: there is no strategy number " << goal << " (the environment pursues "
                 << strategies_.size() << " liveness assumptions). Aborting \n";
            return;
        }
        if ((position_ & g_.env_trans_at(position_)) == bddfalse) {
            out_ << "No move possible. There is no allowed next input!\n";
            return;
        }
        const bdd to = read_bits("To: \n", true, true, false);
        if ((position_ & to & g_.env_trans_at(position_)) == bddfalse) out_ << "Warning: that is an illegal next input!\n";
        bdd trans = position_ & to & strategies_[goal];
        if (trans == bddfalse) {
            out_ << "    -> Error: Input not allowed here.\n";
            if ((position_ & to & g_.env_trans_at(position_)) != bddfalse) out_ << "       -> Actually, that's an internal error!\n";
            return;
        }
        const std::vector<bool> outs = smallest_assignment(trans, next_out_);
        trans &= cube_of(next_out_, outs);
        for (size_t k = 0; k < next_out_.size(); ++k)
            out_ << " - " << g_.spec.bit_name(g_.n_in + static_cast<int>(k)) << "' = " << (outs[k] ? 1 : 0) << "\n";
        goal_lists(trans);
        position_ = g_.unprime(bdd_exist(trans, g_.cube_cur));
    }

    void print_position() {
        for (int b = 0; b < g_.spec.num_bits(); ++b) out_ << (value_of(position_, cur_var(b)) ? "1" : "0");
    }

    /// XMAKETRANS (the smallest next outputs) and XMAKETRANSRANDOM (`random`: the next
    /// state of the strategy's moves chosen bit by bit in the file's order, each bit by a
    /// coin rng() % 2, odd trying 0 first; the inputs are given, so only outputs vary).
    void xmaketrans(bool random) {
        out_ << "\n";
        bdd input = bddtrue;
        for (int b = 0; b < g_.n_in; ++b) {
            char c = 0;
            in_ >> c;
            if (c == '0') input &= bdd_nithvar(next_var(b));
            else if (c == '1') input &= bdd_ithvar(next_var(b));
            else std::cerr << "Error: Illegal XMAKETRANS string given.\n";
        }
        bdd trans = position_ & input & g_.env_trans_at(position_);
        if (trans == bddfalse) {
            out_ << "ERROR\n" << std::flush;
            return;
        }
        if (goal_ >= strategies_.size()) {
            // (The guarantee counter past the environment's strategies, one per assumption:
            // SLUGS reads past its list here; we answer ERROR.)
            std::cerr << "Error: there is no environment strategy number " << goal_ << ".\n";
            out_ << "ERROR\n" << std::flush;
            return;
        }
        trans &= strategies_[goal_];
        if (trans == bddfalse && !random) {
            out_ << "ERROR\n" << std::flush;
            return;
        }
        // (XMAKETRANSRANDOM, as SLUGS's, goes on when the strategy has no move here, i.e.
        // off the winning region: the coins are drawn and the position becomes empty,
        // printed as all zeros.)
        bdd chosen;
        if (random) {
            chosen = trans;
            for (int v : declared_next_) {
                const bool try_zero = rng_.next() % 2 != 0;
                const bdd first = chosen & Game::literal(v, !try_zero);
                chosen = first == bddfalse ? chosen & Game::literal(v, try_zero) : first;
            }
        } else {
            chosen = position_ & cube_of(declared_next_, smallest_assignment(trans, declared_next_));
        }
        const size_t n = g_.sys_goals.size();
        size_t r = goal_;
        for (size_t k = 0; k < n && (g_.sys_goals[r] & chosen) != bddfalse; ++k) r = (r + 1) % n;
        goal_ = r;
        position_ = g_.unprime(bdd_exist(chosen, g_.cube_cur));
        print_position();
        out_ << "," << goal_ << std::endl;
    }

    void xprint(bool inputs) {
        out_ << "\n";
        for (int b = 0; b < g_.spec.num_bits(); ++b)
            if (g_.spec.is_input(b) == inputs) out_ << g_.spec.bit_name(b) << "\n";
        out_ << std::endl;
    }

    void xgetinit() {
        out_ << "\n";
        const bdd init = winning_ & g_.env_init & g_.sys_init;
        // No initial state in the winning region (an unrealizable spec, or a realizable one
        // whose theta_e, or theta_e & theta_s under the robotics semantics, is empty): SLUGS
        // a188d83 prints the empty position, all zeros, with goal 0, and so do we.
        position_ = init == bddfalse ? bddfalse : cube_of(declared_cur_, smallest_assignment(init, declared_cur_));
        goal_ = 0;
        print_position();
        out_ << ",0" << std::endl;
    }

    /// XCOMPLETEINIT `forced` (one of 0, 1, . per bit, inputs then outputs): completes the
    /// forced values to a winning initial state and says, per bit, why it has its value.
    /// With I = theta_e & forced: FAILASSUMPTIONS if I is empty. Else each free bit that I
    /// fixes is 'a' (0) or 'A' (1); then with I & theta_s empty, FAILGUARANTEES and the
    /// smallest completion within I; else the free bits that theta_s fixes are 'g'/'G', and
    /// with W = I & theta_s & Z empty, FORCEDNONWINNING; else the free bits that Z fixes are
    /// 's'/'S' and the rest the smallest completion within W (SLUGS's letters).
    void xcompleteinit() {
        out_ << "\n";
        const int n = g_.spec.num_bits();
        bdd forced = bddtrue;
        for (int b = 0; b < n; ++b) {
            char c = 0;
            in_ >> c;
            if (c == '0') forced &= bdd_nithvar(cur_var(b));
            else if (c == '1') forced &= bdd_ithvar(cur_var(b));
            else if (c != '.') std::cerr << "Error: Illegal XCOMPLETEINIT string given.\n";
        }
        bdd allowed = g_.env_init & forced;
        std::string result(n, '.');
        // Marks the free bits that `set` fixes: `zero` when it must be 0, `one` when 1.
        auto mark = [&](const bdd& set, char zero, char one) {
            for (int b = 0; b < n; ++b) {
                if (result[b] != '.') continue;
                if ((set & bdd_ithvar(cur_var(b))) == bddfalse) result[b] = zero;
                else if ((set & bdd_nithvar(cur_var(b))) == bddfalse) result[b] = one;
            }
        };
        // The smallest completion of the free bits within `set` (not empty).
        auto complete = [&](bdd set) {
            for (int b = 0; b < n; ++b) {
                if (result[b] != '.') continue;
                const bdd zero = set & bdd_nithvar(cur_var(b));
                result[b] = zero == bddfalse ? '1' : '0';
                set = zero == bddfalse ? set & bdd_ithvar(cur_var(b)) : zero;
            }
            out_ << result << std::endl;
        };
        mark(allowed, 'a', 'A');
        if (allowed == bddfalse) {
            out_ << "FAILASSUMPTIONS" << std::endl;
            return;
        }
        if (!realizable_) {
            // The environment's completion: its winning region before theta_s ('s'/'S'),
            // then theta_s ('g'/'G'). Without winning states: FAILGUARANTEES and a
            // completion within I when nothing was forced, else FORCEDNONWINNING.
            const bdd winning = allowed & winning_;
            if (winning == bddfalse) {
                if (forced == bddtrue) {
                    out_ << "FAILGUARANTEES" << std::endl;
                    complete(allowed);
                } else {
                    out_ << "FORCEDNONWINNING" << std::endl;
                }
                return;
            }
            mark(winning, 's', 'S');
            const bdd guaranteed = winning & g_.sys_init;
            if (guaranteed == bddfalse) {
                out_ << "FAILGUARANTEES" << std::endl;
                complete(winning);
                return;
            }
            mark(guaranteed, 'g', 'G');
            complete(guaranteed);
            return;
        }
        const bdd guaranteed = allowed & g_.sys_init;
        if (guaranteed == bddfalse) {
            out_ << "FAILGUARANTEES" << std::endl;
            complete(allowed);
            return;
        }
        mark(guaranteed, 'g', 'G');
        const bdd winning = guaranteed & winning_;
        if (winning == bddfalse) {
            out_ << "FORCEDNONWINNING" << std::endl;
            return;
        }
        mark(winning, 's', 'S');
        complete(winning);
    }

    /// Marks the free ('.') letters of `result` whose bit (BDD variable vars[b]) the
    /// non-empty `set` fixes: `zero` where it must be 0, `one` where it must be 1.
    static void mark_fixed(std::string& result, const std::vector<int>& vars, const bdd& set, char zero, char one) {
        for (size_t b = 0; b < vars.size(); ++b) {
            if (result[b] != '.') continue;
            if ((set & bdd_ithvar(vars[b])) == bddfalse) result[b] = zero;
            else if ((set & bdd_nithvar(vars[b])) == bddfalse) result[b] = one;
        }
    }

    /// Fills the free letters of `result` with the smallest completion within the non-empty
    /// `set` (bit by bit in order, 0 when possible); returns `set` so restricted.
    static bdd complete_free(std::string& result, const std::vector<int>& vars, bdd set) {
        for (size_t b = 0; b < vars.size(); ++b) {
            if (result[b] != '.') continue;
            const bdd zero = set & bdd_nithvar(vars[b]);
            result[b] = zero == bddfalse ? '1' : '0';
            set = zero == bddfalse ? set & bdd_ithvar(vars[b]) : zero;
        }
        return set;
    }

    /// XSTRATEGYTRANSITION `state` `forced` `a` `g`: `state` gives every current bit (0/1,
    /// inputs then outputs), `forced` the next bits (0, 1 or .), a and g the liveness
    /// assumption and guarantee pursued. With T = state & rho_e & forced: FAILASSUMPTIONS if
    /// T is empty; else the free next bits T fixes are 'a'/'A'. With T & rho_s empty:
    /// FAILGUARANTEES, the smallest completion within T, a and g. Else the bits rho_s fixes
    /// are 'g'/'G'; with S = T & rho_s & (strategy for guarantee g) empty: FORCEDNONWINNING.
    /// Else the bits S fixes are 's'/'S'; the rest is the smallest completion within S,
    /// preferring a next state from which some move satisfies rho_e & rho_s; then a (g)
    /// advances by one (modulo the count) when the transition chosen satisfies assumption a
    /// (guarantee g). (SLUGS's letters and order; unrealizable games: counter_transition.)
    /// XSTRATEGYTRANSITION's unrealizable branch: the environment's strategy for assumption
    /// `assumption` comes before rho_s, so that a move forcing the system out of rho_s is
    /// found. With S = T & (strategy for a) empty: FORCEDNONWINNING; else the bits S fixes are
    /// 's'/'S'. With S & rho_s empty: FAILGUARANTEES, the smallest completion within S, a and
    /// g. Else the bits rho_s fixes are 'g'/'G' and the rest is as for realizable games.
    void counter_transition(const bdd& allowed, std::string& result, size_t assumption, size_t guarantee) {
        const bdd moves = allowed & strategies_[assumption];
        if (moves == bddfalse) {
            out_ << "FORCEDNONWINNING" << std::endl;
            return;
        }
        mark_fixed(result, next_, moves, 's', 'S');
        bdd safe = moves & g_.sys_trans;
        if (safe == bddfalse) {
            complete_free(result, next_, moves);
            out_ << "FAILGUARANTEES\n" << result << "\n" << assumption << "\n" << guarantee << std::endl;
            return;
        }
        mark_fixed(result, next_, safe, 'g', 'G');
        finish_transition(safe, result, assumption, guarantee);
    }

    /// Completes the free letters of `result` within the non-empty `moves`, preferring a next
    /// state from which some move satisfies rho_e & rho_s, prints it and the goal numbers:
    /// a (g) advances by one (modulo the count) when the transition chosen satisfies
    /// assumption a (guarantee g).
    void finish_transition(bdd moves, std::string& result, size_t assumption, size_t guarantee) {
        if (safe_next_ == bddfalse) safe_next_ = g_.prime(bdd_exist(g_.sys_trans & g_.env_trans(), g_.cube_next));
        const bdd lookahead = moves & safe_next_;
        if (lookahead != bddfalse) moves = lookahead;
        const bdd chosen = complete_free(result, next_, moves);
        // A goal counts as reached when the transition chosen lies inside it.
        if ((chosen & !g_.env_goals[assumption]) == bddfalse) assumption = (assumption + 1) % g_.env_goals.size();
        if ((chosen & !g_.sys_goals[guarantee]) == bddfalse) guarantee = (guarantee + 1) % g_.sys_goals.size();
        out_ << result << "\n" << assumption << "\n" << guarantee << std::endl;
    }

    void xstrategytransition() {
        out_ << "\n";
        const int n = g_.spec.num_bits();
        bdd state = bddtrue, forced = bddtrue;
        for (int b = 0; b < n; ++b) {
            char c = 0;
            in_ >> c;
            if (c == '0' || c == '1') state &= Game::literal(cur_var(b), c == '1');
            else std::cerr << "Error: Illegal XSTRATEGYTRANSITION string given.\n";
        }
        for (int b = 0; b < n; ++b) {
            char c = 0;
            in_ >> c;
            if (c == '0' || c == '1') forced &= Game::literal(next_var(b), c == '1');
            else if (c != '.') std::cerr << "Error: Illegal XSTRATEGYTRANSITION string given.\n";
        }
        size_t assumption = 0, guarantee = 0;
        if (!(in_ >> assumption >> guarantee) || assumption >= g_.env_goals.size() || guarantee >= g_.sys_goals.size()) {
            // (SLUGS reads past its goal lists here; we refuse.)
            in_.clear();
            std::cerr << "Error: XSTRATEGYTRANSITION needs a liveness assumption number below " << g_.env_goals.size()
                      << " and a liveness guarantee number below " << g_.sys_goals.size() << ".\n";
            out_ << "ERROR\n" << std::flush;
            return;
        }
        const bdd allowed = state & forced & g_.env_trans_at(state);
        if (allowed == bddfalse) {
            out_ << "FAILASSUMPTIONS" << std::endl;
            return;
        }
        std::string result(n, '.');
        mark_fixed(result, next_, allowed, 'a', 'A');
        if (!realizable_) {
            counter_transition(allowed, result, assumption, guarantee);
            return;
        }
        const bdd guaranteed = allowed & g_.sys_trans;
        if (guaranteed == bddfalse) {
            complete_free(result, next_, allowed);
            out_ << "FAILGUARANTEES\n" << result << "\n" << assumption << "\n" << guarantee << std::endl;
            return;
        }
        mark_fixed(result, next_, guaranteed, 'g', 'G');
        bdd moves = guaranteed & strategies_[guarantee];
        if (moves == bddfalse) {
            out_ << "FORCEDNONWINNING" << std::endl;
            return;
        }
        mark_fixed(result, next_, moves, 's', 'S');
        finish_transition(moves, result, assumption, guarantee);
    }
};

}  // namespace

int run_interactive(const Game& g, const PreferredMoves& pm, std::istream& in, std::ostream& out) {
    return Shell(g, true, pm.winning, positional_strategies(g, pm), in, out).run();
}

int run_counter_interactive(Game& g, std::istream& in, std::ostream& out) {
    const EnvSolution env = solve_env(g, true);
    std::vector<bdd> strategies = env_positional_strategies(g, env);
    const bdd winning = env.z.back();
    g.freeze_order();
    return Shell(g, false, winning, std::move(strategies), in, out).run();
}

}  // namespace gk
