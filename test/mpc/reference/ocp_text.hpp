// Text dump format of one OcpProblem (and optionally a solution), for benchmark instance
// dumps that other solvers can read.
//
//   ocp <N> <nx> <nu> <nc> <nc_N>                 header: first line (the reader also accepts
//                                                  comments and blank lines before it)
//   # comment lines start with '#'; blank lines are ignored
//   x0 0 <nx> 1 <values>
//   <name> <k> <rows> <cols> <values, row-major>  for every step k = 0..N-1 and name in
//                                                  A B c Q S R q r C D lb ub lbu ubu
//   Q <N> ... / q <N> ... / C <N> ... / lb <N> ... / ub <N> ...   terminal blocks
//   xsol <k> <nx> 1 <values>  (k = 0..N), usol <k> <nu> 1 <values>  (k = 0..N-1)   optional
//   status <word>                                  last line, always present
//
// Vectors have cols = 1. Values are printed with %.17g, so a write/read round trip is exact;
// "no bound" is printed as +-1e+20. Blocks may come in any order between the header and the
// status line, but each exactly once; an empty block (e.g. C with nc = 0) has no values.
#pragma once

#include "test/mpc/reference/ocp_problem.hpp"

#include <iosfwd>
#include <string>

namespace locopush::test {

/// Writes the problem, the solution if sol != nullptr, and "status <status>" (an empty status
/// is written as "none"; whitespace inside it is replaced by '_').
void write_ocp_text(std::ostream& out, const OcpProblem& p, const OcpSolution* sol, const std::string& status);

/// Reads one dump. On success fills p, *sol (left empty when the file has no solution blocks)
/// and *status (each pointer may be null) and returns true. On failure returns false and, if
/// error != nullptr, sets it to "line <n>: <what is wrong>".
bool read_ocp_text(std::istream& in, OcpProblem& p, OcpSolution* sol, std::string* status, std::string* error);

}  // namespace locopush::test
