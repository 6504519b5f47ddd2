// A file that breaks the memory rules on purpose: the scanner's CTest registration expects
// heap_scan to FAIL on this folder (WILL_FAIL). Never include or build it.
#include <vector>

struct Planted {
  std::vector<double> samples;
  double* buffer = new double[16];
};
