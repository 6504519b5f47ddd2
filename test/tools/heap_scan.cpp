#include "heap_scan.hpp"

#include <cctype>
#include <regex>
#include <utility>

namespace locopush::tools {
namespace {

struct CompiledRule {
  Rule rule;
  std::regex pattern;
};

const std::vector<CompiledRule>& compiled_rules() {
  static const std::vector<CompiledRule> table = [] {
    const std::pair<Rule, const char*> spec[] = {
        {{"new-expression", "new expressions and operator new (heap allocation)"},
         R"(\bnew\b)"},
        {{"delete-expression", "delete expressions (deleted functions '= delete' are fine)"},
         R"((^|[^=\s])\s*\bdelete\b)"},
        {{"c-allocation", "malloc, calloc, realloc, free, aligned_alloc, posix_memalign, alloca, strdup"},
         R"(\b(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|alloca|strdup)\s*\()"},
        {{"std-container", "standard containers, strings, streams and type erasure that allocate"},
         R"(\bstd\s*::\s*(vector|basic_string|string|wstring|u16string|u32string|function|map|multimap|unordered_map|unordered_multimap|set|multiset|unordered_set|unordered_multiset|list|forward_list|deque|queue|priority_queue|stack|any|regex|stringstream|ostringstream|istringstream|cout|cerr|clog|ifstream|ofstream|fstream)\b)"},
        {{"smart-pointer", "shared_ptr, unique_ptr, weak_ptr, make_shared, make_unique, allocate_shared"},
         R"(\b(shared_ptr|unique_ptr|weak_ptr|make_shared|make_unique|allocate_shared)\b)"},
        {{"allocating-header", "headers whose purpose is allocating types"},
         R"(#\s*include\s*<(vector|string|map|unordered_map|set|unordered_set|list|forward_list|deque|queue|stack|memory|functional|iostream|sstream|fstream|regex|any|memory_resource)>)"},
        {{"exception", "throw, try, catch"}, R"(\b(throw|try)\b|\bcatch\s*\()"},
        {{"rtti", "dynamic_cast, typeid"}, R"(\b(dynamic_cast|typeid)\b)"},
        {{"eigen-dynamic", "Eigen::Dynamic and the dynamic-size typedefs (MatrixXd, VectorXd, ...)"},
         R"(\bDynamic\b|\b(Matrix|Array)X[Xdfi]?\w*|\b(Row)?VectorX\w*|\bArrayX\w*|\bMatrix[2-4]X\w*|\bMatrixX[2-4]\w*)"},
    };
    std::vector<CompiledRule> out;
    for (const auto& [rule, pattern] : spec) out.push_back({rule, std::regex(pattern)});
    return out;
  }();
  return table;
}

}  // namespace

std::string blank_comments_and_literals(const std::string& s) {
  std::string out = s;
  enum class State { Code, LineComment, BlockComment, String, Char, RawString };
  State state = State::Code;
  std::string raw_end;  // ")delim\"" closing a raw string
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const char next = i + 1 < s.size() ? s[i + 1] : '\0';
    auto blank = [&](std::size_t j) {
      if (out[j] != '\n') out[j] = ' ';
    };
    switch (state) {
      case State::Code:
        if (c == '/' && next == '/') {
          state = State::LineComment;
          blank(i);
        } else if (c == '/' && next == '*') {
          state = State::BlockComment;
          blank(i);
          blank(++i);
        } else if (c == 'R' && next == '"' &&
                   (i == 0 || !(std::isalnum(static_cast<unsigned char>(s[i - 1])) || s[i - 1] == '_'))) {
          const std::size_t open = s.find('(', i + 2);
          if (open == std::string::npos) break;
          raw_end = ")" + s.substr(i + 2, open - (i + 2)) + "\"";
          state = State::RawString;
          for (std::size_t j = i; j <= open; ++j) blank(j);
          i = open;
        } else if (c == '"') {
          state = State::String;
        } else if (c == '\'' && !(i > 0 && std::isxdigit(static_cast<unsigned char>(s[i - 1])) &&
                                  std::isxdigit(static_cast<unsigned char>(next)))) {
          // A quote between hex digits is a digit separator (1'000'000), not a char literal.
          state = State::Char;
        }
        break;
      case State::LineComment:
        if (c == '\n') {
          state = State::Code;
        } else {
          blank(i);
        }
        break;
      case State::BlockComment:
        if (c == '*' && next == '/') {
          blank(i);
          blank(++i);
          state = State::Code;
        } else {
          blank(i);
        }
        break;
      case State::String:
      case State::Char: {
        const char close = state == State::String ? '"' : '\'';
        if (c == '\\') {
          blank(i);
          if (i + 1 < s.size()) blank(++i);
        } else if (c == close) {
          state = State::Code;
        } else {
          blank(i);
        }
        break;
      }
      case State::RawString:
        if (s.compare(i, raw_end.size(), raw_end) == 0) {
          for (std::size_t j = i; j < i + raw_end.size(); ++j) blank(j);
          i += raw_end.size() - 1;
          state = State::Code;
        } else {
          blank(i);
        }
        break;
    }
  }
  return out;
}

std::vector<Finding> scan_source(const std::string& source) {
  const std::string code = blank_comments_and_literals(source);
  std::vector<Finding> findings;
  int line_no = 0;
  std::size_t start = 0;
  while (start <= code.size()) {
    std::size_t end = code.find('\n', start);
    if (end == std::string::npos) end = code.size();
    const std::string line = code.substr(start, end - start);
    ++line_no;
    for (const CompiledRule& r : compiled_rules()) {
      std::smatch m;
      if (std::regex_search(line, m, r.pattern)) {
        findings.push_back({line_no, r.rule.name, m.str(0)});
      }
    }
    if (end == code.size()) break;
    start = end + 1;
  }
  return findings;
}

const std::vector<Rule>& rules() {
  static const std::vector<Rule> list = [] {
    std::vector<Rule> out;
    for (const CompiledRule& r : compiled_rules()) out.push_back(r.rule);
    return out;
  }();
  return list;
}

}  // namespace locopush::tools
