#include "cafes/core/version.hpp"

// The build passes every number (CMakeLists.txt, cafes_core).
#if !defined(CAFES_VERSION) || !defined(CAFES_IPOPT_VERSION) || !defined(CAFES_NLOPT_VERSION) || \
    !defined(CAFES_CGAL_VERSION) || !defined(CAFES_EIGEN_VERSION) || !defined(CAFES_BOOST_VERSION) || \
    !defined(CAFES_NLOHMANN_JSON_VERSION)
#error "the build must define the CAFES_*_VERSION strings"
#endif

namespace cafes {

const char* version() { return CAFES_VERSION; }

std::string generator() { return std::string("cafes ") + CAFES_VERSION; }

const BuildInfo& build_info() {
  static const BuildInfo info{CAFES_VERSION,       CAFES_IPOPT_VERSION, CAFES_NLOPT_VERSION,         CAFES_CGAL_VERSION,
                              CAFES_EIGEN_VERSION, CAFES_BOOST_VERSION, CAFES_NLOHMANN_JSON_VERSION};
  return info;
}

}  // namespace cafes
