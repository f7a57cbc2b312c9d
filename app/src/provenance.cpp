#include "ferro/app/provenance.hpp"

#include <fstream>
#include <limits>

namespace ferro::app {

const char* ferroVersion() {
  return
#include "ferro/app/version.inc"
      ;
}

double loadAverage1m() {
  std::ifstream in("/proc/loadavg");
  double load = std::numeric_limits<double>::quiet_NaN();
  in >> load;
  return load;
}

}  // namespace ferro::app
