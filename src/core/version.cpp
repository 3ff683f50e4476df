// The compiled library's version string.
#include "scenelab/core/version.hpp"

#include "scenelab/version.hpp"

namespace scenelab {
const char* version() { return SCENELAB_VERSION_STRING; }
}  // namespace scenelab
