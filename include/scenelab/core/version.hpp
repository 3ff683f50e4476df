// The version of the scenelab library a program runs against (compare with the
// SCENELAB_VERSION_* macros of the headers it was compiled with).
#pragma once

namespace scenelab {
/// "MAJOR.MINOR.PATCH" of the compiled library.
const char* version();
}  // namespace scenelab
