// The parsed contents of a .slugsin file: declared bits and the formulas of each section.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gk {

/// One node of the formula DAG. Children always have smaller indices than their parent,
/// so a single pass in index order evaluates or translates every node after its operands.
struct FormulaNode {
    enum Op : uint8_t { FALSE_, TRUE_, VAR, NOT, AND, OR, XOR };
    Op op;
    int a = -1;      ///< first operand (node index) for NOT/AND/OR/XOR; bit index for VAR
    int b = -1;      ///< second operand for AND/OR/XOR
    bool primed = false;  ///< for VAR: the next-step copy x'
};

/// The sections whose lines are formulas, in the order of SLUGS's documentation.
enum Section { ENV_INIT, SYS_INIT, ENV_TRANS, SYS_TRANS, ENV_LIVENESS, SYS_LIVENESS, NUM_FORMULA_SECTIONS };

/// A .slugsin specification (SLUGS's `doc/input_formats.md`; Ehlers and Raman, CAV 2016).
/// Bits are numbered in declaration order: inputs 0..n-1, then outputs n..n+m-1.
struct Spec {
    std::string path;
    std::vector<std::string> inputs;
    std::vector<std::string> outputs;
    std::vector<FormulaNode> nodes;                          ///< shared node pool
    std::vector<int> formulas[NUM_FORMULA_SECTIONS];         ///< root node of each line
    /// Roots of the INIT lines marked by a "## Variable limits: " comment (SLUGS's
    /// structured compiler writes one before each integer variable's range constraint).
    std::vector<int> variable_limits;
    /// Of each formula line (same indices as `formulas`): its line number in the file, and
    /// the property name of a "## name" comment before it (trimmed; empty when none, or
    /// when a declaration or formula line came between), as SLUGS's --analyzeAssumptions
    /// names assumptions.
    std::vector<int> line_numbers[NUM_FORMULA_SECTIONS];
    std::vector<std::string> property_names[NUM_FORMULA_SECTIONS];
    /// The bits in the order the file declares them (SLUGS's variable order, in which an
    /// output may come before an input).
    std::vector<int> declaration_order;

    int num_bits() const { return static_cast<int>(inputs.size() + outputs.size()); }
    const std::string& bit_name(int bit) const {
        return bit < static_cast<int>(inputs.size()) ? inputs[bit] : outputs[bit - inputs.size()];
    }
    bool is_input(int bit) const { return bit < static_cast<int>(inputs.size()); }
};

}  // namespace gk
