// The revision the binary was built from (host/git_revision.hpp): taken at
// build time, not configure time, so a rebuild after a commit or an edit
// records what it was built from.
#include "git_revision.hpp"

#include "mixstress_git_revision.hpp"  // generated in the build tree

namespace mixstress {
const char* git_revision() { return MIXSTRESS_GIT_REVISION_TEXT; }
}  // namespace mixstress
