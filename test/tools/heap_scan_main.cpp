// heap_scan DIR|FILE... : scans every C++ source and header below the arguments for heap and
// dynamic constructs (see heap_scan.hpp) and prints one line per finding, compiler style.
// Exit status: 0 clean, 1 findings, 2 usage error or an argument that does not exist (a
// scan that silently found nothing to read must not pass).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "heap_scan.hpp"

namespace fs = std::filesystem;

namespace {

bool is_cpp_source(const fs::path& p) {
  static const char* const kExtensions[] = {".hpp", ".h", ".hh", ".hxx", ".cpp", ".cc",
                                            ".cxx", ".c", ".ipp", ".inl", ".in"};
  const std::string ext = p.extension().string();
  return std::any_of(std::begin(kExtensions), std::end(kExtensions),
                     [&](const char* e) { return ext == e; });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: heap_scan DIR|FILE...\n");
    return 2;
  }
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path root(argv[i]);
    std::error_code ec;
    if (fs::is_regular_file(root, ec)) {
      files.push_back(root);
    } else if (fs::is_directory(root, ec)) {
      for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.is_regular_file() && is_cpp_source(entry.path())) files.push_back(entry.path());
      }
    } else {
      std::fprintf(stderr, "heap_scan: %s: no such file or directory\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "heap_scan: no C++ sources under the given paths\n");
    return 2;
  }
  std::size_t total = 0;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    for (const auto& f : locopush::tools::scan_source(text.str())) {
      std::printf("%s:%d: forbidden %s: '%s'\n", file.string().c_str(), f.line, f.rule.c_str(),
                  f.excerpt.c_str());
      ++total;
    }
  }
  std::printf("heap_scan: %zu files, %zu findings\n", files.size(), total);
  return total == 0 ? 0 : 1;
}
