// .slugsin parser (rules in parser.hpp).
#include "parser.hpp"

#include <fstream>
#include <sstream>
#include <unordered_map>

#include "diagnostics.hpp"

namespace gk {
namespace {

struct Token {
    std::string text;
};

/// `s` without leading and trailing white space (C's isspace: blank, tab, CR, LF, VT, FF).
std::string trimmed(const std::string& s) {
    const char* ws = " \t\r\n\v\f";
    const size_t a = s.find_first_not_of(ws);
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(ws) - a + 1);
}

/// Splits one line into blank-separated tokens.
std::vector<std::string> tokenize(const std::string& line) {
    std::vector<std::string> out;
    size_t i = 0, n = line.size();
    while (i < n) {
        while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) ++i;
        if (i >= n) break;
        size_t j = i;
        while (j < n && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r' || line[j] == '\f' || line[j] == '\v')) ++j;
        out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

bool is_operator_token(const std::string& t) {
    return t == "!" || t == "|" || t == "&" || t == "^" || t == "$" || t == "?" || t == "0" || t == "1";
}

bool all_digits(const std::string& t) {
    if (t.empty() || t.size() > 9) return false;
    for (char c : t)
        if (c < '0' || c > '9') return false;
    return true;
}

/// Kind of a bit reference: 0 input, 1 output, 2 primed input, 3 primed output.
const char* kind_text(int kind) {
    static const char* texts[] = {"an input", "an output", "a primed input", "a primed output"};
    return texts[kind];
}

const char* section_names[] = {"ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS"};

/// Which kinds (bit mask over kind_text's numbering) each formula section may use.
int allowed_kinds(Section s) {
    switch (s) {
        case ENV_INIT: return 1;
        case SYS_INIT: return 1 | 2;
        case ENV_TRANS: return 1 | 2 | 4;
        default: return 15;
    }
}

const char* section_rule(Section s) {
    switch (s) {
        case ENV_INIT: return "unprimed inputs";
        case SYS_INIT: return "unprimed inputs and outputs";
        case ENV_TRANS: return "unprimed bits and primed inputs";
        default: return "any bit";
    }
}

class Parser {
public:
    Parser(Spec& spec, const std::string& path) : spec_(spec), path_(path) {}

    void parse(const std::string& text) {
        std::istringstream in(text);
        std::string line;
        int lineno = 0;
        int section = -1;  // -1 none, 100 INPUT, 101 OUTPUT, else Section
        bool limit_next = false;  // the next formula line is a "## Variable limits: " line
        std::string property_name;  // of the last "## name" comment, until a declaration or formula line
        while (std::getline(in, line)) {
            ++lineno;
            std::vector<std::string> toks = tokenize(line);
            if (!toks.empty() && toks[0][0] == '#') {
                // SLUGS's structured compiler marks the range constraint of an integer
                // variable with this comment before its INIT line (--analyzeInitialPositions).
                const size_t at = line.find_first_not_of(" \t");
                if (line.compare(at, 20, "## Variable limits: ") == 0) limit_next = true;
                if (line.compare(at, 2, "##") == 0) property_name = trimmed(line.substr(at + 2));
                continue;
            }
            if (toks.empty()) continue;
            if (toks[0][0] == '[') {
                std::string header;
                for (size_t k = 0; k < toks.size(); ++k) header += (k ? " " : "") + toks[k];
                section = section_of(header);
                limit_next = false;
                if (section == -2)
                    throw located_error(path_, lineno, "unknown section '" + header +
                        "' (expected [INPUT], [OUTPUT], [ENV_INIT], [SYS_INIT], [ENV_TRANS], [SYS_TRANS], [ENV_LIVENESS] or [SYS_LIVENESS])");
                continue;
            }
            if (section == -1)
                throw located_error(path_, lineno, "'" + toks[0] + "' is outside any section (a section header such as [INPUT] must come first)");
            if (section == 100 || section == 101) {
                declare(toks, lineno, section == 100);
            } else {
                spec_.formulas[section].push_back(parse_formula(toks, lineno, static_cast<Section>(section)));
                spec_.line_numbers[section].push_back(lineno);
                spec_.property_names[section].push_back(property_name);
                if (limit_next && (section == ENV_INIT || section == SYS_INIT))
                    spec_.variable_limits.push_back(spec_.formulas[section].back());
            }
            limit_next = false;
            property_name.clear();
        }
    }

private:
    Spec& spec_;
    const std::string& path_;
    // bit name -> bit index, for unprimed names; kinds are derived from the index.
    std::unordered_map<std::string, int> bits_;
    std::vector<std::pair<std::string, bool>> decl_order_;  // (name, is_input)

    static int section_of(const std::string& header) {
        static const char* names[] = {"[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]", "[SYS_TRANS]", "[ENV_LIVENESS]", "[SYS_LIVENESS]"};
        if (header == "[INPUT]") return 100;
        if (header == "[OUTPUT]") return 101;
        for (int s = 0; s < NUM_FORMULA_SECTIONS; ++s)
            if (header == names[s]) return s;
        return -2;
    }

    void declare(const std::vector<std::string>& toks, int lineno, bool input) {
        const std::string& name = toks[0];
        if (toks.size() > 1)
            throw located_error(path_, lineno, "stray token '" + toks[1] + "' after the variable name '" + name + "'");
        if (is_operator_token(name) || name.find('\'') != std::string::npos || name[0] == '[')
            throw located_error(path_, lineno, "'" + name + "' is not a valid variable name (it must not contain a prime ' nor be an operator ! & | ^ $ ? 0 1)");
        if (bits_.count(name))
            throw located_error(path_, lineno, "variable '" + name + "' is declared twice");
        // Bit indices are provisional (declaration order); finish() renumbers inputs first.
        bits_[name] = static_cast<int>(decl_order_.size());
        decl_order_.push_back({name, input});
        (input ? spec_.inputs : spec_.outputs).push_back(name);
    }

public:
    /// Renumbers provisional bit indices so that inputs come first (declaration order
    /// within each kind), as Spec requires.
    void finish() {
        std::vector<int> final_index(decl_order_.size());
        int ni = 0, no = 0, n_in = static_cast<int>(spec_.inputs.size());
        for (size_t k = 0; k < decl_order_.size(); ++k)
            final_index[k] = decl_order_[k].second ? ni++ : n_in + no++;
        spec_.declaration_order = final_index;
        for (FormulaNode& node : spec_.nodes)
            if (node.op == FormulaNode::VAR) node.a = final_index[node.a];
    }

private:
    int add_node(FormulaNode n) {
        spec_.nodes.push_back(n);
        return static_cast<int>(spec_.nodes.size()) - 1;
    }

    int variable(const std::string& tok, int lineno, Section s) {
        bool primed = !tok.empty() && tok.back() == '\'';
        std::string base = primed ? tok.substr(0, tok.size() - 1) : tok;
        auto it = bits_.find(base);
        if (it == bits_.end() || base.find('\'') != std::string::npos)
            throw located_error(path_, lineno, "unknown variable '" + tok + "'");
        bool input = decl_order_[it->second].second;
        int kind = (input ? 0 : 1) + (primed ? 2 : 0);
        if (!(allowed_kinds(s) & (1 << kind)))
            throw located_error(path_, lineno, std::string(kind_text(kind)) + " '" + tok + "' is not allowed in [" +
                                section_names[s] + "] (it may use " + section_rule(s) + ")");
        FormulaNode n{FormulaNode::VAR};
        n.a = it->second;
        n.primed = primed;
        return add_node(n);
    }

    /// Reads one prefix formula from all tokens of a line, iteratively (lines can be
    /// thousands of operators deep). Returns the root node index.
    int parse_formula(const std::vector<std::string>& toks, int lineno, Section s) {
        struct Frame {
            int op;          // FormulaNode::NOT/AND/OR/XOR, or -1 for a memo buffer
            int needed;
            std::vector<int> got;
        };
        std::vector<Frame> frames;
        std::vector<int> buffer_frames;  // indices into frames of open memo buffers
        size_t pos = 0;
        auto take = [&]() -> const std::string& {
            if (pos >= toks.size())
                throw located_error(path_, lineno, "premature end of formula after '" + toks.back() + "' (an operand is missing)");
            return toks[pos++];
        };
        for (;;) {
            const std::string& tok = take();
            int value = -1;
            if (tok == "!") {
                frames.push_back({FormulaNode::NOT, 1, {}});
            } else if (tok == "&" || tok == "|" || tok == "^") {
                int op = tok == "&" ? FormulaNode::AND : tok == "|" ? FormulaNode::OR : FormulaNode::XOR;
                frames.push_back({op, 2, {}});
            } else if (tok == "0" || tok == "1") {
                value = add_node(FormulaNode{tok == "1" ? FormulaNode::TRUE_ : FormulaNode::FALSE_});
            } else if (tok == "$") {
                const std::string& ntok = take();
                if (!all_digits(ntok))
                    throw located_error(path_, lineno, "expected the number of memo-buffer entries after '$', found '" + ntok + "'");
                int n = std::stoi(ntok);
                if (n == 0) throw located_error(path_, lineno, "a memo buffer '$ 0' needs at least one entry");
                frames.push_back({-1, n, {}});
                buffer_frames.push_back(static_cast<int>(frames.size()) - 1);
            } else if (tok == "?") {
                const std::string& ntok = take();
                if (!all_digits(ntok))
                    throw located_error(path_, lineno, "expected an entry number after '?', found '" + ntok + "'");
                if (buffer_frames.empty()) throw located_error(path_, lineno, "'? " + ntok + "' outside any memo buffer '$'");
                int i = std::stoi(ntok);
                const Frame& buf = frames[buffer_frames.back()];
                if (i >= static_cast<int>(buf.got.size()))
                    throw located_error(path_, lineno, "'? " + ntok + "' recalls a memo-buffer entry that has not been stored yet (entries stored: " +
                                        std::to_string(buf.got.size()) + ")");
                value = buf.got[i];
            } else {
                value = variable(tok, lineno, s);
            }
            // Feed completed values up the frame stack.
            while (value >= 0) {
                if (frames.empty()) {
                    if (pos < toks.size())
                        throw located_error(path_, lineno, "stray token '" + toks[pos] + "' after a complete formula");
                    return value;
                }
                Frame& f = frames.back();
                f.got.push_back(value);
                if (static_cast<int>(f.got.size()) < f.needed) break;
                if (f.op == -1) {
                    value = f.got.back();
                    buffer_frames.pop_back();
                } else if (f.op == FormulaNode::NOT) {
                    FormulaNode n{FormulaNode::NOT};
                    n.a = f.got[0];
                    value = add_node(n);
                } else {
                    FormulaNode n{static_cast<FormulaNode::Op>(f.op)};
                    n.a = f.got[0];
                    n.b = f.got[1];
                    value = add_node(n);
                }
                frames.pop_back();
            }
        }
    }
};

}  // namespace

Spec parse_slugsin(const std::string& text, const std::string& path) {
    Spec spec;
    spec.path = path;
    Parser p(spec, path);
    p.parse(text);
    p.finish();
    return spec;
}

Spec read_slugsin(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SpecError(path + ": error: cannot open the input file");
    std::ostringstream buf;
    buf << in.rdbuf();
    if (in.bad()) throw SpecError(path + ": error: cannot read the input file");
    return parse_slugsin(buf.str(), path);
}

}  // namespace gk
