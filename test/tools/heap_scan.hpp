// The memory rules made checkable: finds heap and dynamic constructs in C++ source text.
// Comments, string literals and character literals are blanked before matching, so a rule
// mentioned in a comment is not a finding and a construct hidden in a macro body is.
#pragma once

#include <string>
#include <vector>

namespace locopush::tools {

struct Finding {
  int line = 0;          ///< 1-based line in the scanned text
  std::string rule;      ///< short name of the rule that matched, e.g. "std-container"
  std::string excerpt;   ///< the matched text
};

/// Replaces comments, string and character literals by spaces, keeping line breaks.
std::string blank_comments_and_literals(const std::string& source);

/// Every forbidden construct in one translation unit's text.
std::vector<Finding> scan_source(const std::string& source);

/// The rules, for the report: name and what it forbids.
struct Rule {
  const char* name;
  const char* forbids;
};
const std::vector<Rule>& rules();

}  // namespace locopush::tools
